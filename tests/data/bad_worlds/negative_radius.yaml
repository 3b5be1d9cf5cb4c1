world:
  name: bad
  size: [6.0, 4.0]
  wall_height: 2.5
start: [0.5, 0.5, 90]
obstacles:
  - circle: {center: [1, 1], radius: -0.3}
