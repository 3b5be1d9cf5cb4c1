# An office floor for multi-path navigation (a topological graph of taught paths): one straight
# corridor, 17 m x 2.4 m (x 0.5-17.5, y 4.3-6.7, centre line y = 5.5), with three rooms off each
# side, each 5.6-5.7 m x 3.8 m and entered through a doorway in the corridor wall: a 1.5 m gap
# between two textured door-frame posts (boxes 6 cm x 24 cm, 2.1 m tall), 1.38 m clear.
# Rooms (door centre x), west to east:
#   south side (y 0.5-4.3): kitchen (2.3), copy_room (8), meeting_room (13.6);
#   north side (y 6.7-10.5): office (4.4), lab (10), library (15.7).
# The doors of the two sides are staggered: every room has its own door front (door x, 5.5).
# Each room is furnished like the lounge: four furniture boxes (shelf, a corner piece, a table,
# one by the door) and five posters (two on the back wall, side walls, the room side of the
# door wall).
# The corridor walls are plain (shade 222) and hung with notice boards, posters, art prints and
# fire extinguisher signs about every 1.3 m at 0.3-1.6 m; beside every doorway a name plate
# (east of the door) and a room number plate (west of it), 0.4 m wide at 0.8-1.5 m, and across
# the corridor from every door a board at 0.3-1.6 m (what a robot leaving the room faces).
# The door-frame posts give the doorways depth (near, vertical, textured edges), so a robot
# passing through them can tell a sideways drift from a turn.
# End walls: the stairwell door, a floor plan and an exit route sign (west), the fire exit, its
# sign and an evacuation plan (east).
# 96 landmarks, each with its own procedural seed (500-595).
# Paths (all fields spacing 0.32, width 0.45, lookahead 0.6; 14 paths, 79.0 m of route):
#   corridor_east / corridor_west: along the centre line between the west end (1.2, 5.5) and
#     the east end (16.8, 5.5), 15.6 m each, one shared lane: the door fronts lie on it, both
#     walls stay 1.2 m away (in view of both Pioneer cameras) and the people have room to pass;
#   ROOM (six): from its door front straight through the doorway, 0.8 m into the room, then
#     diagonally to the room's place 2.6 m from the door (4.0 m);
#   ROOM_out (six): the same way back, ending at the door front facing across the corridor.
# Every location is kept for both robots (Nao and Pioneer clearance): 798 in all, 153 per
# corridor path, 42 per room path, 40 per ROOM_out path.
# Two people (radius 0.25, 1.7 m tall) walk along the corridor at 0.25 m/s, 0.75 m either side
# of the centre line, and bounce off the end walls. Nothing else moves.
# rooms: and places: (for run --goal) name the corridor and room polygons and the places.
world:
  name: building
  size: [18, 11]
  wall_height: 2.5
  seed: 5
  lighting: 1.0
walls:
  # outer walls
  - points: [[0.5, 0.5], [17.5, 0.5], [17.5, 10.5], [0.5, 10.5], [0.5, 0.5]]
    texture: {kind: plain, shade: 222}
  # south corridor wall, broken by the doorways
  - points: [[0.5, 4.3], [1.55, 4.3]]
    texture: {kind: plain, shade: 222}
  - points: [[3.05, 4.3], [7.25, 4.3]]
    texture: {kind: plain, shade: 222}
  - points: [[8.75, 4.3], [12.85, 4.3]]
    texture: {kind: plain, shade: 222}
  - points: [[14.35, 4.3], [17.5, 4.3]]
    texture: {kind: plain, shade: 222}
  # north corridor wall, broken by the doorways
  - points: [[0.5, 6.7], [3.65, 6.7]]
    texture: {kind: plain, shade: 222}
  - points: [[5.15, 6.7], [9.25, 6.7]]
    texture: {kind: plain, shade: 222}
  - points: [[10.75, 6.7], [14.95, 6.7]]
    texture: {kind: plain, shade: 222}
  - points: [[16.45, 6.7], [17.5, 6.7]]
    texture: {kind: plain, shade: 222}
  # walls between the rooms
  - points: [[6.2, 0.5], [6.2, 4.3]]
    texture: {kind: plain, shade: 222}
  - points: [[6.2, 6.7], [6.2, 10.5]]
    texture: {kind: plain, shade: 222}
  - points: [[11.8, 0.5], [11.8, 4.3]]
    texture: {kind: plain, shade: 222}
  - points: [[11.8, 6.7], [11.8, 10.5]]
    texture: {kind: plain, shade: 222}
landmarks:
  # corridor: end walls, door plates, boards across from the doors, then the wall decoration
  - name: stairwell_door
    segment: [[0.51, 6.0], [0.51, 5.2]]
    bottom: 0.0
    top: 2.1
    texture: {kind: procedural, seed: 500}
  - name: floor_plan
    segment: [[0.51, 5.1], [0.51, 4.5]]
    bottom: 0.6
    top: 1.5
    texture: {kind: procedural, seed: 501}
  - name: fire_exit_door
    segment: [[17.49, 4.95], [17.49, 5.75]]
    bottom: 0.0
    top: 2.1
    texture: {kind: procedural, seed: 502}
  - name: fire_exit_sign
    segment: [[17.49, 5.85], [17.49, 6.3]]
    bottom: 0.6
    top: 1.5
    texture: {kind: procedural, seed: 503}
  - name: evacuation_plan
    segment: [[17.49, 4.5], [17.49, 4.9]]
    bottom: 0.5
    top: 1.4
    texture: {kind: procedural, seed: 588}
  - name: exit_route_sign
    segment: [[0.51, 6.5], [0.51, 6.1]]
    bottom: 0.5
    top: 1.4
    texture: {kind: procedural, seed: 589}
  - name: kitchen_door_sign
    segment: [[3.15, 4.31], [3.55, 4.31]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 504}
  - name: kitchen_room_number
    segment: [[1.05, 4.31], [1.45, 4.31]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 505}
  - name: kitchen_door_frame_east
    box: {center: [3.02, 4.3], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 506}
  - name: kitchen_door_frame_west
    box: {center: [1.58, 4.3], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 507}
  - name: kitchen_opposite_board
    segment: [[1.75, 6.69], [2.85, 6.69]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 508}
  - name: copy_room_door_sign
    segment: [[8.85, 4.31], [9.25, 4.31]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 509}
  - name: copy_room_room_number
    segment: [[6.75, 4.31], [7.15, 4.31]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 510}
  - name: copy_room_door_frame_east
    box: {center: [8.72, 4.3], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 511}
  - name: copy_room_door_frame_west
    box: {center: [7.28, 4.3], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 512}
  - name: copy_room_opposite_board
    segment: [[7.45, 6.69], [8.55, 6.69]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 513}
  - name: meeting_room_door_sign
    segment: [[14.45, 4.31], [14.85, 4.31]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 514}
  - name: meeting_room_room_number
    segment: [[12.35, 4.31], [12.75, 4.31]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 515}
  - name: meeting_room_door_frame_east
    box: {center: [14.32, 4.3], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 516}
  - name: meeting_room_door_frame_west
    box: {center: [12.88, 4.3], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 517}
  - name: meeting_room_opposite_board
    segment: [[13.05, 6.69], [14.15, 6.69]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 518}
  - name: office_door_sign
    segment: [[5.25, 6.69], [5.65, 6.69]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 519}
  - name: office_room_number
    segment: [[3.15, 6.69], [3.55, 6.69]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 520}
  - name: office_door_frame_east
    box: {center: [5.12, 6.7], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 521}
  - name: office_door_frame_west
    box: {center: [3.68, 6.7], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 522}
  - name: office_opposite_board
    segment: [[3.85, 4.31], [4.95, 4.31]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 523}
  - name: lab_door_sign
    segment: [[10.85, 6.69], [11.25, 6.69]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 524}
  - name: lab_room_number
    segment: [[8.75, 6.69], [9.15, 6.69]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 525}
  - name: lab_door_frame_east
    box: {center: [10.72, 6.7], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 526}
  - name: lab_door_frame_west
    box: {center: [9.28, 6.7], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 527}
  - name: lab_opposite_board
    segment: [[9.45, 4.31], [10.55, 4.31]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 528}
  - name: library_door_sign
    segment: [[16.55, 6.69], [16.95, 6.69]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 529}
  - name: library_room_number
    segment: [[14.45, 6.69], [14.85, 6.69]]
    bottom: 0.8
    top: 1.5
    texture: {kind: procedural, seed: 530}
  - name: library_door_frame_east
    box: {center: [16.42, 6.7], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 531}
  - name: library_door_frame_west
    box: {center: [14.98, 6.7], size: [0.06, 0.24], angle: 0}
    height: 2.1
    texture: {kind: procedural, seed: 532}
  - name: library_opposite_board
    segment: [[15.15, 4.31], [16.25, 4.31]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 533}
  - name: corridor_south_notice_board_1
    segment: [[5.4, 4.31], [6.3, 4.31]]
    bottom: 0.4
    top: 1.5
    texture: {kind: procedural, seed: 534}
  - name: corridor_south_poster_2
    segment: [[11.05, 4.31], [11.85, 4.31]]
    bottom: 0.3
    top: 1.3
    texture: {kind: procedural, seed: 535}
  - name: corridor_south_fire_extinguisher_sign_3
    segment: [[16.66, 4.31], [17.16, 4.31]]
    bottom: 0.5
    top: 1.6
    texture: {kind: procedural, seed: 536}
  - name: corridor_north_art_print_1
    segment: [[0.69, 6.69], [1.49, 6.69]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 537}
  - name: corridor_north_event_poster_2
    segment: [[6.2, 6.69], [6.9, 6.69]]
    bottom: 0.3
    top: 1.2
    texture: {kind: procedural, seed: 538}
  - name: corridor_north_notice_board_3
    segment: [[11.7, 6.69], [12.6, 6.69]]
    bottom: 0.4
    top: 1.5
    texture: {kind: procedural, seed: 539}
  # kitchen (south side, x 0.5-6.2)
  - name: kitchen_cupboard
    box: {center: [0.75, 2.3], size: [0.45, 1.3], angle: 0}
    height: 1.1
    texture: {kind: procedural, seed: 540}
  - name: kitchen_counter
    box: {center: [1.25, 0.85], size: [1.1, 0.6], angle: 0}
    height: 0.9
    texture: {kind: procedural, seed: 541}
  - name: kitchen_table
    box: {center: [5.45, 1.9], size: [0.9, 1.3], angle: 0}
    height: 0.75
    texture: {kind: procedural, seed: 542}
  - name: kitchen_fridge
    box: {center: [5.75, 3.8], size: [0.7, 0.7], angle: 0}
    height: 1.2
    texture: {kind: procedural, seed: 543}
  - name: kitchen_menu_board
    segment: [[2.8, 0.51], [4.2, 0.51]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 544}
  - name: kitchen_recipe_poster
    segment: [[4.5, 0.51], [5.3, 0.51]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 590}
  - name: kitchen_calendar
    segment: [[6.19, 3.3], [6.19, 2.3]]
    bottom: 0.4
    top: 1.5
    texture: {kind: procedural, seed: 545}
  - name: kitchen_clock_poster
    segment: [[0.51, 3.4], [0.51, 2.7]]
    bottom: 0.5
    top: 1.4
    texture: {kind: procedural, seed: 546}
  - name: kitchen_rota
    segment: [[0.65, 4.29], [1.45, 4.29]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 547}
  # copy_room (south side, x 6.2-11.8)
  - name: copy_room_paper_shelf
    box: {center: [6.45, 2.3], size: [0.4, 1.2], angle: 0}
    height: 1.2
    texture: {kind: procedural, seed: 548}
  - name: copy_room_shredder
    box: {center: [6.8, 0.8], size: [0.8, 0.5], angle: 0}
    height: 0.8
    texture: {kind: procedural, seed: 549}
  - name: copy_room_copier
    box: {center: [11.05, 1.9], size: [0.8, 1.1], angle: 0}
    height: 1.0
    texture: {kind: procedural, seed: 550}
  - name: copy_room_toner_cabinet
    box: {center: [11.4, 3.85], size: [0.6, 0.6], angle: 0}
    height: 1.1
    texture: {kind: procedural, seed: 551}
  - name: copy_room_printer_guide
    segment: [[8.6, 0.51], [9.8, 0.51]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 552}
  - name: copy_room_paper_poster
    segment: [[10.1, 0.51], [10.9, 0.51]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 591}
  - name: copy_room_safety_poster
    segment: [[11.79, 3.3], [11.79, 2.4]]
    bottom: 0.4
    top: 1.5
    texture: {kind: procedural, seed: 553}
  - name: copy_room_paper_sizes
    segment: [[6.21, 3.4], [6.21, 2.7]]
    bottom: 0.5
    top: 1.4
    texture: {kind: procedural, seed: 554}
  - name: copy_room_queue_notice
    segment: [[6.35, 4.29], [7.15, 4.29]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 555}
  # meeting_room (south side, x 11.8-17.5)
  - name: meeting_room_sideboard
    box: {center: [12.05, 2.3], size: [0.45, 1.4], angle: 0}
    height: 0.9
    texture: {kind: procedural, seed: 556}
  - name: meeting_room_plant
    box: {center: [12.25, 0.8], size: [0.5, 0.5], angle: 0}
    height: 1.1
    texture: {kind: procedural, seed: 557}
  - name: meeting_room_meeting_table
    box: {center: [16.75, 1.9], size: [1.0, 1.6], angle: 0}
    height: 0.75
    texture: {kind: procedural, seed: 558}
  - name: meeting_room_projector_cart
    box: {center: [17.1, 3.85], size: [0.6, 0.6], angle: 0}
    height: 1.0
    texture: {kind: procedural, seed: 559}
  - name: meeting_room_whiteboard
    segment: [[14.0, 0.51], [15.6, 0.51]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 560}
  - name: meeting_room_agenda_poster
    segment: [[15.8, 0.51], [16.6, 0.51]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 592}
  - name: meeting_room_screen
    segment: [[17.49, 3.3], [17.49, 2.2]]
    bottom: 0.4
    top: 1.5
    texture: {kind: procedural, seed: 561}
  - name: meeting_room_agenda_board
    segment: [[11.81, 3.4], [11.81, 2.6]]
    bottom: 0.5
    top: 1.4
    texture: {kind: procedural, seed: 562}
  - name: meeting_room_booking_sheet
    segment: [[11.95, 4.29], [12.65, 4.29]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 563}
  # office (north side, x 0.5-6.2)
  - name: office_filing_cabinet
    box: {center: [5.95, 8.7], size: [0.45, 1.0], angle: 0}
    height: 1.2
    texture: {kind: procedural, seed: 564}
  - name: office_bookcase
    box: {center: [5.5, 10.25], size: [1.0, 0.4], angle: 0}
    height: 1.2
    texture: {kind: procedural, seed: 565}
  - name: office_desk
    box: {center: [1.25, 9.1], size: [0.8, 1.4], angle: 0}
    height: 0.75
    texture: {kind: procedural, seed: 566}
  - name: office_armchair
    box: {center: [0.95, 7.2], size: [0.7, 0.7], angle: 0}
    height: 0.8
    texture: {kind: procedural, seed: 567}
  - name: office_wall_calendar
    segment: [[3.8, 10.49], [2.6, 10.49]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 568}
  - name: office_team_photo
    segment: [[2.3, 10.49], [1.5, 10.49]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 593}
  - name: office_painting
    segment: [[0.51, 7.7], [0.51, 8.7]]
    bottom: 0.4
    top: 1.5
    texture: {kind: procedural, seed: 569}
  - name: office_certificate
    segment: [[6.19, 7.6], [6.19, 8.2]]
    bottom: 0.5
    top: 1.4
    texture: {kind: procedural, seed: 570}
  - name: office_coat_poster
    segment: [[6.05, 6.71], [5.35, 6.71]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 571}
  # lab (north side, x 6.2-11.8)
  - name: lab_chemical_cabinet
    box: {center: [11.55, 8.7], size: [0.45, 1.3], angle: 0}
    height: 1.2
    texture: {kind: procedural, seed: 572}
  - name: lab_fume_hood
    box: {center: [11.05, 10.15], size: [1.1, 0.6], angle: 0}
    height: 1.2
    texture: {kind: procedural, seed: 573}
  - name: lab_bench
    box: {center: [6.95, 9.1], size: [0.8, 1.6], angle: 0}
    height: 0.9
    texture: {kind: procedural, seed: 574}
  - name: lab_robot_crate
    box: {center: [6.65, 7.15], size: [0.7, 0.6], angle: 0}
    height: 0.8
    texture: {kind: procedural, seed: 575}
  - name: lab_hazard_chart
    segment: [[9.45, 10.49], [8.15, 10.49]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 576}
  - name: lab_safety_poster
    segment: [[7.9, 10.49], [7.1, 10.49]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 594}
  - name: lab_periodic_table
    segment: [[6.21, 7.7], [6.21, 8.8]]
    bottom: 0.4
    top: 1.5
    texture: {kind: procedural, seed: 577}
  - name: lab_lab_rules
    segment: [[11.79, 7.6], [11.79, 8.3]]
    bottom: 0.5
    top: 1.4
    texture: {kind: procedural, seed: 578}
  - name: lab_eyewash_sign
    segment: [[11.65, 6.71], [11.05, 6.71]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 579}
  # library (north side, x 11.8-17.5)
  - name: library_bookshelf
    box: {center: [17.25, 8.7], size: [0.4, 1.4], angle: 0}
    height: 1.2
    texture: {kind: procedural, seed: 580}
  - name: library_reading_lamp_table
    box: {center: [17.0, 10.15], size: [0.6, 0.6], angle: 0}
    height: 0.8
    texture: {kind: procedural, seed: 581}
  - name: library_study_table
    box: {center: [12.55, 9.1], size: [0.9, 1.4], angle: 0}
    height: 0.75
    texture: {kind: procedural, seed: 582}
  - name: library_book_trolley
    box: {center: [12.25, 7.1], size: [0.7, 0.5], angle: 0}
    height: 1.0
    texture: {kind: procedural, seed: 583}
  - name: library_reading_poster
    segment: [[15.2, 10.49], [13.8, 10.49]]
    bottom: 0.3
    top: 1.6
    texture: {kind: procedural, seed: 584}
  - name: library_author_poster
    segment: [[13.6, 10.49], [12.8, 10.49]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 595}
  - name: library_world_map
    segment: [[11.81, 7.7], [11.81, 8.9]]
    bottom: 0.4
    top: 1.5
    texture: {kind: procedural, seed: 585}
  - name: library_quiet_sign
    segment: [[17.49, 7.6], [17.49, 8.2]]
    bottom: 0.5
    top: 1.4
    texture: {kind: procedural, seed: 586}
  - name: library_opening_hours
    segment: [[17.35, 6.71], [16.65, 6.71]]
    bottom: 0.4
    top: 1.4
    texture: {kind: procedural, seed: 587}
obstacles:
  # two people walking along the corridor, one each side of the centre line
  - circle: {center: [5.0, 4.75], radius: 0.25}
    velocity: [0.25, 0.0]
    height: 1.7
    shade: 75
  - circle: {center: [12.5, 6.25], radius: 0.25}
    velocity: [-0.25, 0.0]
    height: 1.7
    shade: 85
start: [1.2, 5.5, 0]
paths:
  corridor_east:
    route: [[1.2, 5.5], [16.8, 5.5]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [16.8, 5.5], radius: 0.5}
    starts: {center: [1.2, 5.5], radius: 0.3}
  corridor_west:
    route: [[16.8, 5.5], [1.2, 5.5]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [1.2, 5.5], radius: 0.5}
    starts: {center: [16.8, 5.5], radius: 0.3}
  kitchen:
    route: [[2.3, 5.5], [2.3, 3.5], [3.6, 2.0]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [3.6, 2.0], radius: 0.5}
    starts: {center: [2.3, 5.5], radius: 0.3}
  kitchen_out:
    route: [[3.6, 2.0], [2.3, 3.5], [2.3, 5.5]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [2.3, 5.5], radius: 0.45}
    starts: {center: [3.6, 2.0], radius: 0.3}
  copy_room:
    route: [[8.0, 5.5], [8.0, 3.5], [9.3, 2.0]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [9.3, 2.0], radius: 0.5}
    starts: {center: [8.0, 5.5], radius: 0.3}
  copy_room_out:
    route: [[9.3, 2.0], [8.0, 3.5], [8.0, 5.5]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [8.0, 5.5], radius: 0.45}
    starts: {center: [9.3, 2.0], radius: 0.3}
  meeting_room:
    route: [[13.6, 5.5], [13.6, 3.5], [14.9, 2.0]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [14.9, 2.0], radius: 0.5}
    starts: {center: [13.6, 5.5], radius: 0.3}
  meeting_room_out:
    route: [[14.9, 2.0], [13.6, 3.5], [13.6, 5.5]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [13.6, 5.5], radius: 0.45}
    starts: {center: [14.9, 2.0], radius: 0.3}
  office:
    route: [[4.4, 5.5], [4.4, 7.5], [3.1, 9.0]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [3.1, 9.0], radius: 0.5}
    starts: {center: [4.4, 5.5], radius: 0.3}
  office_out:
    route: [[3.1, 9.0], [4.4, 7.5], [4.4, 5.5]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [4.4, 5.5], radius: 0.45}
    starts: {center: [3.1, 9.0], radius: 0.3}
  lab:
    route: [[10.0, 5.5], [10.0, 7.5], [8.7, 9.0]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [8.7, 9.0], radius: 0.5}
    starts: {center: [10.0, 5.5], radius: 0.3}
  lab_out:
    route: [[8.7, 9.0], [10.0, 7.5], [10.0, 5.5]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [10.0, 5.5], radius: 0.45}
    starts: {center: [8.7, 9.0], radius: 0.3}
  library:
    route: [[15.7, 5.5], [15.7, 7.5], [14.4, 9.0]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [14.4, 9.0], radius: 0.5}
    starts: {center: [15.7, 5.5], radius: 0.3}
  library_out:
    route: [[14.4, 9.0], [15.7, 7.5], [15.7, 5.5]]
    field: {spacing: 0.32, width: 0.45, lookahead: 0.6}
    target: {center: [15.7, 5.5], radius: 0.45}
    starts: {center: [14.4, 9.0], radius: 0.3}
rooms:
  corridor: [[0.5, 4.3], [17.5, 4.3], [17.5, 6.7], [0.5, 6.7]]
  kitchen: [[0.5, 0.5], [6.2, 0.5], [6.2, 4.3], [0.5, 4.3]]
  copy_room: [[6.2, 0.5], [11.8, 0.5], [11.8, 4.3], [6.2, 4.3]]
  meeting_room: [[11.8, 0.5], [17.5, 0.5], [17.5, 4.3], [11.8, 4.3]]
  office: [[0.5, 6.7], [6.2, 6.7], [6.2, 10.5], [0.5, 10.5]]
  lab: [[6.2, 6.7], [11.8, 6.7], [11.8, 10.5], [6.2, 10.5]]
  library: [[11.8, 6.7], [17.5, 6.7], [17.5, 10.5], [11.8, 10.5]]
places:
  west_end: {center: [1.2, 5.5], radius: 0.5}
  east_end: {center: [16.8, 5.5], radius: 0.5}
  kitchen: {center: [3.6, 2.0], radius: 0.5}
  copy_room: {center: [9.3, 2.0], radius: 0.5}
  meeting_room: {center: [14.9, 2.0], radius: 0.5}
  office: {center: [3.1, 9.0], radius: 0.5}
  lab: {center: [8.7, 9.0], radius: 0.5}
  library: {center: [14.4, 9.0], radius: 0.5}
