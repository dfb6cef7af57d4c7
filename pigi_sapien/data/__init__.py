"""Datasets: skeletons of sampled problems labelled by real refinement, stored as JSON folders."""
