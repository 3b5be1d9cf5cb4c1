world:
  name: bad
  size: [6.0, 4.0]
start: [0.5, 0.5, 90]
