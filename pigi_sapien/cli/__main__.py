"""`python -m pigi_sapien.cli`: the `pigi` command."""

from pigi_sapien.cli.entry import entry

entry()
