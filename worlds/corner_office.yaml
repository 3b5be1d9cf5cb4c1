# An L-shaped office for corners: a 7 m x 2.2 m leg (x 0-7, y 0-2.2) and a 2.2 m x 3.8 m leg
# going up from it (x 3.6-5.8, y 2.2-6). Path `corner` runs east along the first leg and turns
# 90 degrees left into the second at (4.7, 1.1), to a target at its far end. Past the corner
# the first leg goes on as a dead-end niche (x 5.8-7) where no location is taught: a robot that
# overshoots the corner sees only what it was never taught there. Posters (0.2-1.6 m, for the
# Nao's camera 0.5 m up and the Pioneer's 1.0 m) on every wall, the niche's too; a desk, a
# cabinet at the niche's end and a plant. Poster segments run left to right as seen from the
# room.
world:
  name: corner_office
  size: [7, 6]
  wall_height: 2.5
  seed: 8
  lighting: 1.0
walls:
  # the L-shaped outline, counter-clockwise
  - points: [[0, 0], [7, 0], [7, 2.2], [5.8, 2.2], [5.8, 6], [3.6, 6], [3.6, 2.2], [0, 2.2], [0, 0]]
    texture: {kind: plain, shade: 210}
landmarks:
  - name: desk
    box: {center: [1.8, 0.35], size: [1.2, 0.6], angle: 0}
    height: 0.75
    texture: {kind: procedural, seed: 851}
  - name: cabinet
    box: {center: [6.65, 1.1], size: [0.6, 1.0], angle: 0}
    height: 1.2
    texture: {kind: procedural, seed: 852}
  - name: plant
    box: {center: [3.95, 5.65], size: [0.4, 0.4], angle: 0}
    height: 1.0
    texture: {kind: procedural, seed: 853}
  - name: poster1
    segment: [[0.6, 0.01], [0.1, 0.01]]
    bottom: 0.46
    top: 1.17
    texture: {kind: procedural, seed: 801}
  - name: poster2
    segment: [[1.29, 0.01], [0.79, 0.01]]
    bottom: 0.43
    top: 1.43
    texture: {kind: procedural, seed: 802}
  - name: poster3
    segment: [[2.028, 0.01], [1.528, 0.01]]
    bottom: 0.46
    top: 1.55
    texture: {kind: procedural, seed: 803}
  - name: poster4
    segment: [[2.632, 0.01], [2.132, 0.01]]
    bottom: 0.33
    top: 1.29
    texture: {kind: procedural, seed: 804}
  - name: poster5
    segment: [[3.242, 0.01], [2.742, 0.01]]
    bottom: 0.2
    top: 1.5
    texture: {kind: procedural, seed: 805}
  - name: poster6
    segment: [[3.989, 0.01], [3.489, 0.01]]
    bottom: 0.44
    top: 1.19
    texture: {kind: procedural, seed: 806}
  - name: poster7
    segment: [[4.695, 0.01], [4.195, 0.01]]
    bottom: 0.29
    top: 1.44
    texture: {kind: procedural, seed: 807}
  - name: poster8
    segment: [[5.337, 0.01], [4.837, 0.01]]
    bottom: 0.43
    top: 1.59
    texture: {kind: procedural, seed: 808}
  - name: poster9
    segment: [[6.085, 0.01], [5.585, 0.01]]
    bottom: 0.46
    top: 1.55
    texture: {kind: procedural, seed: 809}
  - name: poster10
    segment: [[6.791, 0.01], [6.291, 0.01]]
    bottom: 0.37
    top: 1.55
    texture: {kind: procedural, seed: 810}
  - name: poster11
    segment: [[6.99, 0.6], [6.99, 0.1]]
    bottom: 0.31
    top: 1.36
    texture: {kind: procedural, seed: 811}
  - name: poster12
    segment: [[6.99, 1.272], [6.99, 0.772]]
    bottom: 0.44
    top: 1.12
    texture: {kind: procedural, seed: 812}
  - name: poster13
    segment: [[6.99, 1.881], [6.99, 1.381]]
    bottom: 0.24
    top: 1.58
    texture: {kind: procedural, seed: 813}
  - name: poster14
    segment: [[6.4, 2.19], [6.9, 2.19]]
    bottom: 0.27
    top: 1.23
    texture: {kind: procedural, seed: 814}
  - name: poster15
    segment: [[5.79, 2.8], [5.79, 2.3]]
    bottom: 0.43
    top: 1.05
    texture: {kind: procedural, seed: 815}
  - name: poster16
    segment: [[5.79, 3.54], [5.79, 3.04]]
    bottom: 0.43
    top: 1.19
    texture: {kind: procedural, seed: 816}
  - name: poster17
    segment: [[5.79, 4.168], [5.79, 3.668]]
    bottom: 0.38
    top: 1.36
    texture: {kind: procedural, seed: 817}
  - name: poster18
    segment: [[5.79, 4.808], [5.79, 4.308]]
    bottom: 0.25
    top: 1.46
    texture: {kind: procedural, seed: 818}
  - name: poster19
    segment: [[5.79, 5.509], [5.79, 5.009]]
    bottom: 0.44
    top: 1.13
    texture: {kind: procedural, seed: 819}
  - name: poster20
    segment: [[5.2, 5.99], [5.7, 5.99]]
    bottom: 0.22
    top: 1.0
    texture: {kind: procedural, seed: 820}
  - name: poster21
    segment: [[4.573, 5.99], [5.073, 5.99]]
    bottom: 0.43
    top: 1.32
    texture: {kind: procedural, seed: 821}
  - name: poster22
    segment: [[3.881, 5.99], [4.381, 5.99]]
    bottom: 0.38
    top: 1.38
    texture: {kind: procedural, seed: 822}
  - name: poster23
    segment: [[3.61, 5.4], [3.61, 5.9]]
    bottom: 0.42
    top: 1.01
    texture: {kind: procedural, seed: 823}
  - name: poster24
    segment: [[3.61, 4.743], [3.61, 5.243]]
    bottom: 0.22
    top: 1.08
    texture: {kind: procedural, seed: 824}
  - name: poster25
    segment: [[3.61, 4.008], [3.61, 4.508]]
    bottom: 0.38
    top: 1.47
    texture: {kind: procedural, seed: 825}
  - name: poster26
    segment: [[3.61, 3.317], [3.61, 3.817]]
    bottom: 0.37
    top: 1.48
    texture: {kind: procedural, seed: 826}
  - name: poster27
    segment: [[3.61, 2.623], [3.61, 3.123]]
    bottom: 0.35
    top: 1.33
    texture: {kind: procedural, seed: 827}
  - name: poster28
    segment: [[3.0, 2.19], [3.5, 2.19]]
    bottom: 0.3
    top: 1.4
    texture: {kind: procedural, seed: 828}
  - name: poster29
    segment: [[2.339, 2.19], [2.839, 2.19]]
    bottom: 0.4
    top: 1.29
    texture: {kind: procedural, seed: 829}
  - name: poster30
    segment: [[1.627, 2.19], [2.127, 2.19]]
    bottom: 0.41
    top: 1.02
    texture: {kind: procedural, seed: 830}
  - name: poster31
    segment: [[0.909, 2.19], [1.409, 2.19]]
    bottom: 0.47
    top: 1.2
    texture: {kind: procedural, seed: 831}
  - name: poster32
    segment: [[0.199, 2.19], [0.699, 2.19]]
    bottom: 0.45
    top: 1.3
    texture: {kind: procedural, seed: 832}
  - name: poster33
    segment: [[0.01, 1.6], [0.01, 2.1]]
    bottom: 0.42
    top: 1.5
    texture: {kind: procedural, seed: 833}
  - name: poster34
    segment: [[0.01, 0.953], [0.01, 1.453]]
    bottom: 0.27
    top: 1.46
    texture: {kind: procedural, seed: 834}
  - name: poster35
    segment: [[0.01, 0.276], [0.01, 0.776]]
    bottom: 0.2
    top: 1.12
    texture: {kind: procedural, seed: 835}
start: [0.9, 1.1, 0]
paths:
  corner:
    route: [[0.9, 1.1], [4.7, 1.1], [4.7, 5.1]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [4.7, 5.1], radius: 0.55}
    starts: {center: [0.9, 1.1], radius: 0.5}
