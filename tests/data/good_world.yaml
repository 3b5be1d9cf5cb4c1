# A small valid world using every key of docs/worlds.md (tests/test_world_loader.py).
world:
  name: test-room
  size: [6.0, 4.0]
  wall_height: 2.5
  seed: 7
  lighting: 0.8
walls:
  - points: [[0, 0], [6, 0], [6, 4], [0, 4], [0, 0]]
    texture: {kind: plain, shade: 180}
  - points: [[3, 0], [3, 1.5]]
landmarks:
  - name: poster
    segment: [[1.0, 3.99], [2.0, 3.99]]
    bottom: 0.4
    top: 1.2
    texture: {kind: image, path: textures/poster.png}
  - name: crate
    box: {center: [4.5, 2.0], size: [0.6, 0.4], angle: 30}
    height: 0.8
    texture: {kind: procedural, seed: 12}
obstacles:
  - circle: {center: [1.5, 1.5], radius: 0.25}
    velocity: [0.2, 0.0]
    height: 1.6
    shade: 60
  - box: {center: [5.0, 0.8], size: [0.4, 0.4], angle: 45}
start: [0.5, 0.5, 90]
paths:
  corridor:
    route: [[0.5, 0.5], [0.5, 3.0], [2.5, 3.0]]
    field: {spacing: 0.2}
    target: {center: [2.5, 3.0], radius: 0.4}
  explicit:
    route: [[1.0, 1.0], [2.0, 1.0]]
    locations:
      - [1.0, 1.0, 0]
      - [1.5, 1.0, -90]
    target: {center: [2.0, 1.0], radius: 0.3}
    starts: {center: [1.0, 1.0], radius: 0.2}
