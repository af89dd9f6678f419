"""PNG figures (matplotlib)."""
