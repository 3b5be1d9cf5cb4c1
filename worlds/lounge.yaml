# Experiment 3 of the thesis, second scenario (section 5.3.2, figure 5.8, Tables 5.1-5.2): a
# lounge with a living room (left) and a kitchen (right), joined by an opening in a partial
# wall. Cluttered: sofa, coffee table, TV, armchair, bookshelf, plants, kitchen counter, fridge,
# dining table, posters and paintings. Path `kitchen` runs from the living room to the kitchen
# as a vector field of about 64 locations (spacing 0.32 m, three rows: about 10 per m2, within
# the thesis' 6-14). Two hazards from the thesis' failed runs: a plain white shelf (shade 235,
# an obstacle, not a landmark) beside the path after the bend, which a drifting robot walks
# into, and a person walking across the path, bouncing between the bottom and top walls.
# Furniture is 0.45-1.0 m tall; posters hang at 0.3-1.6 m (Nao camera 0.5 m up, Pioneer's
# 1.0 m). Poster segments run left to right as seen from the room.
world:
  name: lounge
  size: [9, 6]
  wall_height: 2.5
  seed: 4
  lighting: 1.0
walls:
  # outer walls
  - points: [[0, 0], [9, 0], [9, 6], [0, 6], [0, 0]]
    texture: {kind: plain, shade: 205}
  # partial wall between living room and kitchen: lower part
  - points: [[5, 0], [5, 1.5], [5.15, 1.5], [5.15, 0]]
    texture: {kind: plain, shade: 205}
  # upper part
  - points: [[5, 6], [5, 4.6], [5.15, 4.6], [5.15, 6]]
    texture: {kind: plain, shade: 205}
landmarks:
  # living room: sofa and coffee table facing the TV
  - name: sofa
    box: {center: [2, 5.45], size: [2, 0.9], angle: 0}
    height: 0.8
    texture: {kind: procedural, seed: 401}
  - name: coffee_table
    box: {center: [2, 4.4], size: [1, 0.55], angle: 0}
    height: 0.45
    texture: {kind: procedural, seed: 402}
  - name: tv
    segment: [[1.4, 0.01], [2.6, 0.01]]
    bottom: 0.45
    top: 1.15
    texture: {kind: procedural, seed: 403}
  - name: armchair
    box: {center: [0.7, 1], size: [0.8, 0.8], angle: 0}
    height: 0.75
    texture: {kind: procedural, seed: 404}
  - name: bookshelf
    box: {center: [0.25, 4.3], size: [0.35, 1.2], angle: 0}
    height: 1
    texture: {kind: procedural, seed: 405}
  - name: side_table
    box: {center: [2.6, 1.8], size: [0.5, 0.5], angle: 0}
    height: 0.6
    texture: {kind: procedural, seed: 406}
  - name: plant_living
    box: {center: [4.6, 5.6], size: [0.45, 0.45], angle: 0}
    height: 1
    texture: {kind: procedural, seed: 407}
  - name: plant_corner
    box: {center: [4.55, 0.4], size: [0.45, 0.45], angle: 0}
    height: 0.9
    texture: {kind: procedural, seed: 408}
  - name: drinks_cabinet
    box: {center: [4.3, 4.2], size: [0.6, 0.45], angle: 0}
    height: 0.9
    texture: {kind: procedural, seed: 409}
  - name: painting_sea
    segment: [[0.01, 2.6], [0.01, 1.6]]
    bottom: 0.7
    top: 1.5
    texture: {kind: procedural, seed: 410}
  - name: photo
    segment: [[3.2, 5.99], [3.8, 5.99]]
    bottom: 0.6
    top: 1.2
    texture: {kind: procedural, seed: 411}
  - name: painting_city
    segment: [[4.99, 5.7], [4.99, 4.7]]
    bottom: 0.4
    top: 1.3
    texture: {kind: procedural, seed: 412}
  - name: poster_film
    segment: [[4.3, 0.01], [3.5, 0.01]]
    bottom: 0.3
    top: 1.1
    texture: {kind: procedural, seed: 413}
  - name: map_world
    segment: [[4.99, 1.5], [4.99, 0.3]]
    bottom: 0.5
    top: 1.6
    texture: {kind: procedural, seed: 414}
  # kitchen
  - name: counter
    box: {center: [8.68, 2.95], size: [0.6, 1.3], angle: 0}
    height: 0.9
    texture: {kind: procedural, seed: 415}
  - name: stove
    box: {center: [8.68, 1.65], size: [0.6, 1.3], angle: 0}
    height: 0.9
    texture: {kind: procedural, seed: 416}
  - name: cabinets
    segment: [[8.99, 3.4], [8.99, 1.2]]
    bottom: 1
    top: 1.6
    texture: {kind: procedural, seed: 417}
  - name: fridge
    box: {center: [8.6, 4.75], size: [0.7, 0.7], angle: 0}
    height: 1
    texture: {kind: procedural, seed: 418}
  - name: dining_table
    box: {center: [7.6, 0.75], size: [1, 0.7], angle: 0}
    height: 0.75
    texture: {kind: procedural, seed: 419}
  - name: plant_kitchen
    box: {center: [5.45, 5.6], size: [0.45, 0.45], angle: 0}
    height: 0.9
    texture: {kind: procedural, seed: 420}
  - name: calendar
    segment: [[8.9, 0.01], [8.3, 0.01]]
    bottom: 0.4
    top: 1.1
    texture: {kind: procedural, seed: 421}
  - name: kitchen_clock
    segment: [[6.75, 0.01], [6.2, 0.01]]
    bottom: 0.5
    top: 1.2
    texture: {kind: procedural, seed: 422}
  - name: menu_board
    segment: [[6, 5.99], [7, 5.99]]
    bottom: 0.5
    top: 1.4
    texture: {kind: procedural, seed: 423}
  - name: kitchen_window
    segment: [[7.3, 5.99], [8.1, 5.99]]
    bottom: 0.8
    top: 1.6
    texture: {kind: procedural, seed: 424}
  - name: recipe_poster
    segment: [[5.16, 0.4], [5.16, 1.4]]
    bottom: 0.3
    top: 1.1
    texture: {kind: procedural, seed: 425}
obstacles:
  # the white shelf of the thesis' failed runs: plain, 0.58 m left of the route after the bend
  - box: {center: [5.335, 3.37], size: [0.9, 0.35], angle: -26.57}
    height: 1.8
    shade: 235
  # a person walking across the path at 0.25 m/s, bouncing between the bottom and top walls
  - circle: {center: [3.5, 1.0], radius: 0.25}
    velocity: [0.0, 0.25]
    height: 1.7
    shade: 80
start: [1.4, 3, 0]
paths:
  kitchen:
    route: [[1.4, 3.0], [4.4, 3.0], [5.6, 2.4], [7.4, 2.4]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [7.4, 2.4], radius: 0.55}
    starts: {center: [1.4, 3.0], radius: 0.5}
