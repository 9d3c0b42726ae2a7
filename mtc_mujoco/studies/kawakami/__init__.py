"""kawakami."""
