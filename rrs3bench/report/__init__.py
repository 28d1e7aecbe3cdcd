"""Markdown reports like the source paper's tables, with figures (see builder.py)."""
