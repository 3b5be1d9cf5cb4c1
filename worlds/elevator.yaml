# Experiment 3 of the thesis, first scenario (section 5.3.1, figure 5.5, Table 5.1): from a
# corridor, round a corner, to an elevator door - the target and the one distinctive landmark.
# The walls are plain and mostly bare (hard for the feature detectors, as in the thesis); a few
# doors, signs, a notice board, a bench, a bin and a plant decorate them. The path is a vector
# field of about 84 locations at about 9 per m2 (spacing 1/3 m, three rows). Low landmarks
# (0.2-1.2 m) suit the Nao's camera (0.5 m up); doors and signs reach 1.6-2.1 m for the
# Pioneer's (1.0 m up). Poster segments run left to right as seen from the floor in front.
world:
  name: elevator
  size: [7, 5.5]
  wall_height: 2.5
  seed: 3
  lighting: 1.0
walls:
  # an L of corridor (2.2 m wide) and elevator lobby (2.5 m wide)
  - points: [[0, 0], [7, 0], [7, 5.5], [4.5, 5.5], [4.5, 2.2], [0, 2.2], [0, 0]]
    texture: {kind: plain, shade: 228}
landmarks:
  # the target: the elevator door
  - name: elevator_door
    segment: [[5.25, 5.49], [6.25, 5.49]]
    bottom: 0
    top: 2.1
    texture: {kind: procedural, seed: 301}
  - name: elevator_sign
    segment: [[6.35, 5.49], [6.85, 5.49]]
    bottom: 0.6
    top: 1.5
    texture: {kind: procedural, seed: 302}
  - name: floor_plan
    segment: [[4.6, 5.49], [5.15, 5.49]]
    bottom: 0.5
    top: 1.4
    texture: {kind: procedural, seed: 303}
  - name: notice_board
    segment: [[4.51, 4.6], [4.51, 3.4]]
    bottom: 0.4
    top: 1.5
    texture: {kind: procedural, seed: 304}
  - name: fire_hose
    segment: [[6.99, 3], [6.99, 3.6]]
    bottom: 0.3
    top: 1.2
    texture: {kind: procedural, seed: 305}
  - name: painting
    segment: [[6.99, 4.3], [6.99, 5.3]]
    bottom: 0.7
    top: 1.6
    texture: {kind: procedural, seed: 306}
  - name: office_door_a
    segment: [[2.4, 0.01], [3.3, 0.01]]
    bottom: 0
    top: 2
    texture: {kind: procedural, seed: 307}
  - name: calendar
    segment: [[4.4, 2.19], [3.9, 2.19]]
    bottom: 0.5
    top: 1.2
    texture: {kind: procedural, seed: 308}
  - name: poster
    segment: [[3.5, 0.01], [4.3, 0.01]]
    bottom: 0.3
    top: 1.2
    texture: {kind: procedural, seed: 309}
  - name: office_door_b
    segment: [[5.3, 0.01], [6.2, 0.01]]
    bottom: 0
    top: 2
    texture: {kind: procedural, seed: 310}
  - name: department_sign
    segment: [[2, 2.19], [0.8, 2.19]]
    bottom: 0.8
    top: 1.6
    texture: {kind: procedural, seed: 311}
  - name: window
    segment: [[0.01, 0.6], [0.01, 1.6]]
    bottom: 0.3
    top: 1.5
    texture: {kind: procedural, seed: 312}
  - name: bench
    box: {center: [3.2, 1.95], size: [1.2, 0.4], angle: 0}
    height: 0.45
    texture: {kind: procedural, seed: 313}
  - name: bin
    box: {center: [4.75, 2.45], size: [0.35, 0.35], angle: 0}
    height: 0.6
    texture: {kind: procedural, seed: 314}
  - name: plant
    box: {center: [6.72, 0.28], size: [0.45, 0.45], angle: 0}
    height: 1
    texture: {kind: procedural, seed: 315}
start: [0.55, 1.1, 0]
paths:
  elevator:
    route: [[0.55, 1.1], [5.75, 1.1], [5.75, 4.6]]
    field: {spacing: 0.333, width: 0.5, lookahead: 0.6}
    target: {center: [5.75, 4.6], radius: 0.6}
    starts: {center: [0.8, 1.1], radius: 0.5}
