"""Assets: the PartNet-Mobility catalog and loader, derived per-model geometry, convex pieces."""
