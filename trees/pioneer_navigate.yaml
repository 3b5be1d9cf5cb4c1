# The reactive loop of the thesis' third stage (section 3.3.2) on the Pioneer: grab both fixed
# cameras, detect, estimate (over every location: the Pioneer embodiment does not prune, see
# vtm_bt/embodiment/profiles.py), turn a fixed 5 degrees toward the stored heading unless within
# the +-5 degree dead band, move 5 cm, and again, continuously.
name: pioneer-navigate
embodiment: pioneer
root:
  selector:
    name: Navigate
    memory: false
    children:
      - sequence:
          name: Arrived
          children:
            - AtTarget: {}
            - Stop: {}
      - ObstacleAvoid: {}
      - sequence:
          name: Visual step
          memory: true
          children:
            - LookAround: {}
            - Detect: {}
            - EstimateLocation: {}
            - CorrectOrientation: {}
            - StepForward: {}
      - Explore: {}
