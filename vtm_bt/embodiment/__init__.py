"""Embodiments: the leaf bindings and defaults of the Nao and the Pioneer (``profiles``).

The robots' physical descriptions are data in ``vtm_bt.robots``, used by the world and the
drivers; the profiles sit above the leaves (behaviours/) and bind them.
"""
