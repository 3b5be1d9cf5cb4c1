world:
  name: bad
  size: [6.0, 4.0]
  wall_height: 2.5
start: [0.5, 0.5, 90]
landmarks:
  - name: p
    segment: [[1.0, 3.99], [2.0, 3.99]]
    bottom: 0.4
    top: 1.2
    texture: {kind: image, path: textures/missing.png}
