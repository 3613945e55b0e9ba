"""Figures (matplotlib, imported inside each function)."""
