"""Resumable parameter sweeps on every core: the grid, the batches, the store and its plots."""
