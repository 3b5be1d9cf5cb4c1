# Experiment 1 of the thesis (section 5.1, figure 5.1): a "U" path in a maze built for the Nao,
# with about thirty objects (posters) along it. Two legs 1.5 m apart joined by a 1.5 m base:
# 4.5 m of route, taught as 6 locations 0.9 m apart (u6) or 11 locations 0.45 m apart (u11),
# or as a vector field (u). Posters hang at 0.15-1.2 m, where the Nao's camera (0.5 m up) sees
# them; the maze walls are plain. Poster segments run left to right as seen from the corridor.
world:
  name: u_maze
  size: [3, 3.6]
  wall_height: 1.5
  seed: 1
  lighting: 1.0
walls:
  # outer walls
  - points: [[0, 0], [3, 0], [3, 3.6], [0, 3.6], [0, 0]]
    texture: {kind: plain, shade: 215}
  # the divider between the legs
  - points: [[1.35, 0], [1.35, 2.4], [1.65, 2.4], [1.65, 0]]
    texture: {kind: plain, shade: 215}
landmarks:
  - name: poster1
    segment: [[0.01, 0.05], [0.01, 0.55]]
    bottom: 0.15
    top: 0.95
    texture: {kind: procedural, seed: 101}
  - name: poster2
    segment: [[0.01, 0.6], [0.01, 1.1]]
    bottom: 0.25
    top: 1.1
    texture: {kind: procedural, seed: 102}
  - name: poster3
    segment: [[0.01, 1.15], [0.01, 1.65]]
    bottom: 0.2
    top: 0.85
    texture: {kind: procedural, seed: 103}
  - name: poster4
    segment: [[0.01, 1.7], [0.01, 2.2]]
    bottom: 0.3
    top: 1.2
    texture: {kind: procedural, seed: 104}
  - name: poster5
    segment: [[0.01, 2.25], [0.01, 2.75]]
    bottom: 0.15
    top: 0.95
    texture: {kind: procedural, seed: 105}
  - name: poster6
    segment: [[0.01, 2.8], [0.01, 3.3]]
    bottom: 0.25
    top: 1.1
    texture: {kind: procedural, seed: 106}
  - name: poster7
    segment: [[0.05, 3.59], [0.55, 3.59]]
    bottom: 0.25
    top: 1.1
    texture: {kind: procedural, seed: 107}
  - name: poster8
    segment: [[0.6, 3.59], [1.1, 3.59]]
    bottom: 0.2
    top: 0.85
    texture: {kind: procedural, seed: 108}
  - name: poster9
    segment: [[1.15, 3.59], [1.65, 3.59]]
    bottom: 0.3
    top: 1.2
    texture: {kind: procedural, seed: 109}
  - name: poster10
    segment: [[1.7, 3.59], [2.2, 3.59]]
    bottom: 0.15
    top: 0.95
    texture: {kind: procedural, seed: 110}
  - name: poster11
    segment: [[2.25, 3.59], [2.75, 3.59]]
    bottom: 0.25
    top: 1.1
    texture: {kind: procedural, seed: 111}
  - name: poster12
    segment: [[2.99, 3.55], [2.99, 3.05]]
    bottom: 0.2
    top: 0.85
    texture: {kind: procedural, seed: 112}
  - name: poster13
    segment: [[2.99, 3], [2.99, 2.5]]
    bottom: 0.3
    top: 1.2
    texture: {kind: procedural, seed: 113}
  - name: poster14
    segment: [[2.99, 2.45], [2.99, 1.95]]
    bottom: 0.15
    top: 0.95
    texture: {kind: procedural, seed: 114}
  - name: poster15
    segment: [[2.99, 1.9], [2.99, 1.4]]
    bottom: 0.25
    top: 1.1
    texture: {kind: procedural, seed: 115}
  - name: poster16
    segment: [[2.99, 1.35], [2.99, 0.85]]
    bottom: 0.2
    top: 0.85
    texture: {kind: procedural, seed: 116}
  - name: poster17
    segment: [[2.99, 0.8], [2.99, 0.3]]
    bottom: 0.3
    top: 1.2
    texture: {kind: procedural, seed: 117}
  - name: poster18
    segment: [[2.95, 0.01], [2.45, 0.01]]
    bottom: 0.3
    top: 0.95
    texture: {kind: procedural, seed: 118}
  - name: poster19
    segment: [[2.4, 0.01], [1.9, 0.01]]
    bottom: 0.15
    top: 1.1
    texture: {kind: procedural, seed: 119}
  - name: poster20
    segment: [[1.3, 0.01], [0.8, 0.01]]
    bottom: 0.15
    top: 1.1
    texture: {kind: procedural, seed: 120}
  - name: poster21
    segment: [[0.75, 0.01], [0.25, 0.01]]
    bottom: 0.25
    top: 0.85
    texture: {kind: procedural, seed: 121}
  - name: poster22
    segment: [[1.34, 2.35], [1.34, 1.85]]
    bottom: 0.25
    top: 0.85
    texture: {kind: procedural, seed: 122}
  - name: poster23
    segment: [[1.34, 1.8], [1.34, 1.3]]
    bottom: 0.2
    top: 1.2
    texture: {kind: procedural, seed: 123}
  - name: poster24
    segment: [[1.34, 1.25], [1.34, 0.75]]
    bottom: 0.3
    top: 0.95
    texture: {kind: procedural, seed: 124}
  - name: poster25
    segment: [[1.34, 0.7], [1.34, 0.2]]
    bottom: 0.15
    top: 1.1
    texture: {kind: procedural, seed: 125}
  - name: poster26
    segment: [[1.66, 0.05], [1.66, 0.55]]
    bottom: 0.2
    top: 0.95
    texture: {kind: procedural, seed: 126}
  - name: poster27
    segment: [[1.66, 0.6], [1.66, 1.1]]
    bottom: 0.3
    top: 1.1
    texture: {kind: procedural, seed: 127}
  - name: poster28
    segment: [[1.66, 1.15], [1.66, 1.65]]
    bottom: 0.15
    top: 0.85
    texture: {kind: procedural, seed: 128}
  - name: poster29
    segment: [[1.66, 1.7], [1.66, 2.2]]
    bottom: 0.25
    top: 1.2
    texture: {kind: procedural, seed: 129}
start: [0.75, 1.5, 90]
paths:
  u:
    route: [[0.75, 1.5], [0.75, 3], [2.25, 3], [2.25, 1.5]]
    field: {spacing: 0.3, width: 0.3, lookahead: 0.45}
    target: {center: [2.25, 1.5], radius: 0.35}
    starts: {center: [0.75, 1.5], radius: 0.15}
  u6:
    route: [[0.75, 1.5], [0.75, 3], [2.25, 3], [2.25, 1.5]]
    locations:
      - [0.75, 1.5, 90]
      - [0.75, 2.4, 63.4]
      - [1.05, 3, 0]
      - [1.95, 3, -63.4]
      - [2.25, 2.4, -90]
      - [2.25, 1.5, -90]
    target: {center: [2.25, 1.5], radius: 0.3}
    starts: {center: [0.75, 1.5], radius: 0.15}
  u11:
    route: [[0.75, 1.5], [0.75, 3], [2.25, 3], [2.25, 1.5]]
    locations:
      - [0.75, 1.5, 90]
      - [0.75, 1.95, 90]
      - [0.75, 2.4, 90]
      - [0.75, 2.85, 26.6]
      - [1.05, 3, 0]
      - [1.5, 3, 0]
      - [1.95, 3, -26.6]
      - [2.25, 2.85, -90]
      - [2.25, 2.4, -90]
      - [2.25, 1.95, -90]
      - [2.25, 1.5, -90]
    target: {center: [2.25, 1.5], radius: 0.2}
    starts: {center: [0.75, 1.5], radius: 0.15}
