# Experiment 2 of the thesis (section 5.2): a 9-location path through a maze with posters,
# used to measure how often the nearest-neighbour estimate (eq. 4.7) names the right location.
# A serpentine of three corridors between two dividers; the locations are evenly spaced along
# the route, each facing the next. Posters hang at 0.15-1.2 m for the Nao's camera (0.5 m up);
# the maze walls are plain. Poster segments run left to right as seen from the corridor.
world:
  name: maze9
  size: [4.2, 3]
  wall_height: 1.5
  seed: 2
  lighting: 1.0
walls:
  # outer walls
  - points: [[0, 0], [4.2, 0], [4.2, 3], [0, 3], [0, 0]]
    texture: {kind: plain, shade: 210}
  # first divider, from the bottom wall
  - points: [[1.3, 0], [1.3, 1.9], [1.5, 1.9], [1.5, 0]]
    texture: {kind: plain, shade: 210}
  # second divider, from the top wall
  - points: [[2.7, 3], [2.7, 1.1], [2.9, 1.1], [2.9, 3]]
    texture: {kind: plain, shade: 210}
landmarks:
  - name: poster1
    segment: [[0.01, 0.06], [0.01, 0.61]]
    bottom: 0.15
    top: 0.95
    texture: {kind: procedural, seed: 201}
  - name: poster2
    segment: [[0.01, 0.67], [0.01, 1.17]]
    bottom: 0.25
    top: 1.1
    texture: {kind: procedural, seed: 202}
  - name: poster3
    segment: [[0.01, 1.23], [0.01, 1.78]]
    bottom: 0.2
    top: 0.85
    texture: {kind: procedural, seed: 203}
  - name: poster4
    segment: [[0.01, 1.84], [0.01, 2.34]]
    bottom: 0.3
    top: 1.2
    texture: {kind: procedural, seed: 204}
  - name: poster5
    segment: [[0.06, 2.99], [0.61, 2.99]]
    bottom: 0.25
    top: 1.1
    texture: {kind: procedural, seed: 205}
  - name: poster6
    segment: [[0.67, 2.99], [1.17, 2.99]]
    bottom: 0.2
    top: 0.85
    texture: {kind: procedural, seed: 206}
  - name: poster7
    segment: [[1.23, 2.99], [1.78, 2.99]]
    bottom: 0.3
    top: 1.2
    texture: {kind: procedural, seed: 207}
  - name: poster8
    segment: [[1.84, 2.99], [2.34, 2.99]]
    bottom: 0.15
    top: 0.95
    texture: {kind: procedural, seed: 208}
  - name: poster9
    segment: [[2.96, 2.99], [3.51, 2.99]]
    bottom: 0.2
    top: 0.85
    texture: {kind: procedural, seed: 209}
  - name: poster10
    segment: [[3.57, 2.99], [4.07, 2.99]]
    bottom: 0.3
    top: 1.2
    texture: {kind: procedural, seed: 210}
  - name: poster11
    segment: [[4.19, 2.94], [4.19, 2.39]]
    bottom: 0.3
    top: 0.95
    texture: {kind: procedural, seed: 211}
  - name: poster12
    segment: [[4.19, 2.33], [4.19, 1.83]]
    bottom: 0.15
    top: 1.1
    texture: {kind: procedural, seed: 212}
  - name: poster13
    segment: [[4.19, 1.77], [4.19, 1.22]]
    bottom: 0.25
    top: 0.85
    texture: {kind: procedural, seed: 213}
  - name: poster14
    segment: [[4.19, 1.16], [4.19, 0.66]]
    bottom: 0.2
    top: 1.2
    texture: {kind: procedural, seed: 214}
  - name: poster15
    segment: [[4.14, 0.01], [3.59, 0.01]]
    bottom: 0.15
    top: 1.1
    texture: {kind: procedural, seed: 215}
  - name: poster16
    segment: [[3.53, 0.01], [3.03, 0.01]]
    bottom: 0.25
    top: 0.85
    texture: {kind: procedural, seed: 216}
  - name: poster17
    segment: [[2.97, 0.01], [2.42, 0.01]]
    bottom: 0.2
    top: 1.2
    texture: {kind: procedural, seed: 217}
  - name: poster18
    segment: [[2.36, 0.01], [1.86, 0.01]]
    bottom: 0.3
    top: 0.95
    texture: {kind: procedural, seed: 218}
  - name: poster19
    segment: [[1.24, 0.01], [0.69, 0.01]]
    bottom: 0.25
    top: 0.85
    texture: {kind: procedural, seed: 219}
  - name: poster20
    segment: [[0.63, 0.01], [0.13, 0.01]]
    bottom: 0.2
    top: 1.2
    texture: {kind: procedural, seed: 220}
  - name: poster21
    segment: [[1.29, 1.84], [1.29, 1.29]]
    bottom: 0.2
    top: 0.95
    texture: {kind: procedural, seed: 221}
  - name: poster22
    segment: [[1.29, 1.23], [1.29, 0.73]]
    bottom: 0.3
    top: 1.1
    texture: {kind: procedural, seed: 222}
  - name: poster23
    segment: [[1.29, 0.67], [1.29, 0.12]]
    bottom: 0.15
    top: 0.85
    texture: {kind: procedural, seed: 223}
  - name: poster24
    segment: [[1.51, 0.06], [1.51, 0.61]]
    bottom: 0.3
    top: 1.1
    texture: {kind: procedural, seed: 224}
  - name: poster25
    segment: [[1.51, 0.67], [1.51, 1.17]]
    bottom: 0.15
    top: 0.85
    texture: {kind: procedural, seed: 225}
  - name: poster26
    segment: [[1.51, 1.23], [1.51, 1.78]]
    bottom: 0.25
    top: 1.2
    texture: {kind: procedural, seed: 226}
  - name: poster27
    segment: [[2.69, 2.94], [2.69, 2.39]]
    bottom: 0.15
    top: 0.85
    texture: {kind: procedural, seed: 227}
  - name: poster28
    segment: [[2.69, 2.33], [2.69, 1.83]]
    bottom: 0.25
    top: 1.2
    texture: {kind: procedural, seed: 228}
  - name: poster29
    segment: [[2.69, 1.77], [2.69, 1.22]]
    bottom: 0.2
    top: 0.95
    texture: {kind: procedural, seed: 229}
  - name: poster30
    segment: [[2.91, 1.16], [2.91, 1.71]]
    bottom: 0.25
    top: 0.95
    texture: {kind: procedural, seed: 230}
  - name: poster31
    segment: [[2.91, 1.77], [2.91, 2.27]]
    bottom: 0.2
    top: 1.1
    texture: {kind: procedural, seed: 231}
  - name: poster32
    segment: [[2.91, 2.33], [2.91, 2.88]]
    bottom: 0.3
    top: 0.85
    texture: {kind: procedural, seed: 232}
start: [0.65, 0.8, 90]
paths:
  maze9:
    route: [[0.65, 0.8], [0.65, 2.45], [2.1, 2.45], [2.1, 0.55], [3.3, 0.55]]
    locations:
      - [0.65, 0.8, 90]
      - [0.65, 1.575, 90]
      - [0.65, 2.35, 8.4]
      - [1.325, 2.45, 0]
      - [2.1, 2.45, -90]
      - [2.1, 1.675, -90]
      - [2.1, 0.9, -39.5]
      - [2.525, 0.55, 0]
      - [3.3, 0.55, 0]
    target: {center: [3.3, 0.55], radius: 0.3}
    starts: {center: [0.65, 0.8], radius: 0.15}
