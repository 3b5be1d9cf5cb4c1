embodiment: nao
root:
  sequence:
    children:
      - Stop: {}
      - ObstacleAvoid:
          range: far
