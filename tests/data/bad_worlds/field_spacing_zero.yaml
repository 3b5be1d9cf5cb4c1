world:
  name: bad
  size: [6.0, 4.0]
  wall_height: 2.5
start: [0.5, 0.5, 90]
paths:
  p:
    route: [[1, 1], [2, 1]]
    field: {spacing: 0, width: 0.5}
    target: {center: [2, 1], radius: 0.3}
