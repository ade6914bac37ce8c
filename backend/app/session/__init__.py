"""The live editing session (``/api/session``): the connection, per-revision jobs, batches."""
