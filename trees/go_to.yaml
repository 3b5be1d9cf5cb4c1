# Go to a named place of a map of several paths (teach --all-paths; run --goal PLACE): look
# around, detect, estimate the nearest stored location (the whole map at first, then its
# neighbourhood), follow the shortest route from there to the goal over the map's graph (the
# heading comes from the route, so a junction turns toward wherever the goal lies), step;
# stop at the goal place. Obstacle avoidance has priority over the visual step; with nothing
# detected, or no route from the estimate, the robot explores. Runs on either embodiment.
name: go-to
embodiment: nao
root:
  selector:
    name: Go to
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
            # both robots prune at building scale: by neighbourhood (docs/maps.md)
            - EstimateLocation: {prune: true}
            - FollowRoute: {}
            - CorrectOrientation: {}
            - StepForward: {}
      - Explore: {}
