"""Taught paths: object models, training locations (vector fields), teaching, the map file."""
