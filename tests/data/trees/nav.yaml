# The docs/trees.md example, with a subtree, a retry and a timeout (tests/test_tree_loader.py).
name: nav
embodiment: nao
blackboard:
  /nav/path: kitchen
root:
  selector:
    name: Navigate
    memory: false
    children:
      - subtree: {file: arrived.yaml}
      - ObstacleAvoid: {range: 0.5}
      - retry:
          name: Keep trying
          times: 3
          child:
            sequence:
              name: Visual step
              memory: true
              children:
                - LookAround: {}
                - Detect: {min_matches: 7}
                - timeout:
                    seconds: 2.5
                    child:
                      StepForward: null
