world:
  name: bad
  size: big
  wall_height: 2.5
start: [0.5, 0.5, 90]
