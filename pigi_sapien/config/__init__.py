"""Typed, validated configuration files (task YAML)."""
