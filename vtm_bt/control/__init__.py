"""Reactive control rules as plain state machines: sensor readings in, motion commands out.

No py_trees, no drivers: a thin leaf (behaviours/) reads the sensors, steps the machine and
sends the commands it returns.
"""
