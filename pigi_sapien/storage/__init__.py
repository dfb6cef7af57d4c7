"""Storage: output folders that pigi writes whole, replaces only when it wrote them, and never loses."""

from pigi_sapien.storage.folder import OutputFolder
from pigi_sapien.storage.guard import MARKER, OutputError, check_target

__all__ = ["MARKER", "OutputError", "OutputFolder", "check_target"]
