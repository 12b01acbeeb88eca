"""Backends: binary encoding and object files (and, later, fast VM code generation)."""
