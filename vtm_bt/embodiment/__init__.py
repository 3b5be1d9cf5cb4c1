"""Embodiments: the Nao humanoid and the Pioneer wheeled base (DESIGN.md, "Embodiments")."""
