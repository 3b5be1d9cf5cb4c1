# Repeat a taught path with the Nao (thesis section 5.3): look around, detect, estimate the
# nearest stored location, turn to its heading, step 25 cm; stop at the target. Obstacle
# avoidance has priority over the visual step; with nothing detected the robot explores.
name: nao-navigate
embodiment: nao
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
