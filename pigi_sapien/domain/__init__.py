"""The symbolic side: pure, hashable data types and the kitchen domain (no SAPIEN, no torch)."""
