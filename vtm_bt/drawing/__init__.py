"""Pictures: the world from above, a run over it, and the experiments' charts (BGR images).

Drawing sits above the world, the map and the trace: it imports them, and nothing below
imports it.
"""
