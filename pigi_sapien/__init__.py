"""pigi-sapien: PIGINet plan-feasibility prediction for TAMP in SAPIEN kitchen worlds."""

__version__ = "0.1.0"
