"""Cited parameter sets shipped as TOML files."""
