"""The scene document and the way from a scene to a solved field.

``document`` parses, validates, migrates and writes scene files (``checks`` holds the schema
and semantic checks), ``generators`` expand scene elements into constrained particles
(``expansion_cache`` keeps those expansions while dragging), and ``pipeline.solve_scene``
gathers the constraints and solves them.
"""
