"""Subcommands of the `gaitfit` CLI, discovered by `gaitfit.cli` (one module each)."""
