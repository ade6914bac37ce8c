"""Editing simulation frames with a designed flow: the flow map of a field over an edit time,
scalars carried backward along it, velocities pushed forward by its Jacobian, point sets moved."""
