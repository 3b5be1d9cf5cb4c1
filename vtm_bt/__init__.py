"""vtm-bt: a behaviour-tree controller for visual-topological navigation of indoor robots.

Lengths are metres, angles inside the code are radians (degrees only in files and on the
command line), poses are (x, y, heading) with heading 0 along +x, counter-clockwise positive.
"""

__version__ = "0.1.0"
