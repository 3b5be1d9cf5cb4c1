"""py_trees leaves of vtm-bt, one module per family.

Every leaf is thin: it reads the blackboard, calls the numerical core (vtm_bt.vision,
vtm_bt.localisation) or the driver, writes the blackboard and returns a status. Per-run resources
arrive through ``setup(**kwargs)`` as py_trees passes them from ``BehaviourTree.setup``:

- ``driver``: a vtm_bt.drivers.base.Driver
- ``actuators``: a vtm_bt.drivers.ownership.Actuators over that driver: every motion command
  goes through it and returns a handle, so that a leaf stops only its own motion
- ``indexed_map``: a vtm_bt.localisation.indexed_map.IndexedMap (the taught map, its matcher
  index and search space)

Embodiments differ only in the parameters they bind (vtm_bt.embodiment.profiles).
"""

from behaviours.localisation import AtTarget, EstimateLocation, FollowRoute
from behaviours.motion import CorrectOrientation, Explore, StepForward, Stop
from behaviours.perception import Detect, LookAround
from behaviours.safety import ObstacleAvoid

__all__ = [
    "AtTarget",
    "CorrectOrientation",
    "Detect",
    "EstimateLocation",
    "Explore",
    "FollowRoute",
    "LookAround",
    "ObstacleAvoid",
    "StepForward",
    "Stop",
]
