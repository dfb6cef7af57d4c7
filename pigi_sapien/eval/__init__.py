"""Evaluation: the planners side by side on the committed test sets (replay from recorded effort; live
planning comes next)."""
