"""free jump."""
