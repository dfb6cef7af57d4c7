"""The robot: Fetch from mani-skill's installed assets, and the derived files motion planning needs."""
