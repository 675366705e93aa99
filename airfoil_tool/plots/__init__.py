"""Matplotlib figures, one module per stage. Imported lazily by the CLI (matplotlib is heavy)."""
