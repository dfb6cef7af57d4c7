"""Solved plans executed under physics in the ManiSkill3 environments (`pigi execute`)."""
