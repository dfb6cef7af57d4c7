"""Planning: FORBID-SEARCH for distinct skeletons and (later) BATCH-SORTED-TAMP with its scorers."""
