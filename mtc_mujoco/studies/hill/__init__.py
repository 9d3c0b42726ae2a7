"""hill."""
