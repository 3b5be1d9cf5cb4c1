"""Taught paths: training locations (vector fields), the taught map, the map file.

Teaching itself drives a robot and lives above the drivers (``vtm_bt.teaching``).
"""
