"""The `pigi` command."""
