"""Subcommands of the ``fmcwtrack`` CLI, discovered by name (see fmcwtrack.cli)."""
