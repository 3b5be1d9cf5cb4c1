"""Pictures: the world from above and a run over it (OpenCV, BGR images), and the experiments'
figures (matplotlib, saved as PNG, SVG or PDF by the file's extension).

Drawing sits above the world, the map and the trace: it imports them, and nothing below
imports it.
"""
