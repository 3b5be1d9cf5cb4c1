world:
  name: bad
  size: [6.0, 4.0]
  wall_height: 2.5
start: [0.5, 0.5, 90]
obstacles:
  - box: {center: [1, 1], size: [0.5, -0.5]}
