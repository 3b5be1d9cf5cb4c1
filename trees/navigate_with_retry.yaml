# Navigation with a recovery: localisation is retried (twice, turning a little in between)
# before the robot explores. Shows a subtree and decorators; runs on either embodiment.
name: navigate-with-retry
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
            - retry:
                name: Retry localisation
                times: 2
                child:
                  selector:
                    name: Localise or nudge
                    memory: true
                    children:
                      - subtree: {file: localise.yaml}
                      - success_is_failure:
                          child:
                            Explore: {name: Nudge, turn: 20}
            - CorrectOrientation: {}
            - StepForward: {}
      - Explore: {}
