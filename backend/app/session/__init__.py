"""The live editing session (``/api/session``): binary batches, per-revision jobs, the connection."""
