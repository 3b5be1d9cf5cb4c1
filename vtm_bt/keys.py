"""Blackboard keys: the contract between the runner and the leaves.

The leaves (behaviours/) write and read these; the runner reads /nav/arrived, /nav/gave_up
and /nav/steps to end a run and writes /nav/goal. One place so that a typo is an import
error, not a silent new key. Namespaces: /perception, /localisation, /motion, /safety, /nav.
"""

FRAMES = "/perception/frames"  # list[Frame] of the last look-around
FEATURES = "/perception/features"  # list[ViewFeatures] of the last look-around's frames
DETECTIONS = "/perception/detections"  # list[Detection] currently remembered
ESTIMATE = "/localisation/estimate"  # Estimate of the last EstimateLocation
OBJECTS = "/localisation/objects"  # set[int] of model ids to match next (pruned), or None = all
CORRECTION = "/motion/correction"  # radians of the last heading correction (CCW), or None
STEPS = "/nav/steps"  # int: visual steps walked
ARRIVED = "/nav/arrived"  # bool: the tree believes it reached the target
GAVE_UP = "/nav/gave_up"  # str: why a leaf gave the run up (the runner ends it)
GOAL = "/nav/goal"  # str: the named place to go to (run --goal), or unset: the map's target
ROUTE = "/nav/route"  # RouteStep: the route on from the last estimate (FollowRoute)
NEAREST = "/safety/nearest"  # float: nearest range reading, metres
AVOIDING = "/safety/avoiding"  # bool: ObstacleAvoid is evading
