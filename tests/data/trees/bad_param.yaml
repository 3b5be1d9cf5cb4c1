embodiment: nao
root:
  sequence:
    children:
      - ObstacleAvoid: {rang: 0.4}
