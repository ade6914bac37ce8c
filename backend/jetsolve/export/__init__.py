"""From a solved field or scene to files: computation first, then one of the formats' writers.

``fields`` samples a field on a grid and writes it in any grid format, with a report;
``guides`` traces a scene's streamlines and writes them as guide curves (OBJ or PLY).
"""
