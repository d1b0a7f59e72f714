# corridor: a long (40 m), plain corridor with two doors into small rooms and a window at the
# end; few features, the hard case for scan matching along its length. Format: docs/worlds.md.
name: corridor
description: A 40 x 2.4 m corridor, two doors into small rooms, a window at the east end.

materials:
  plaster: 0.7
  door_frame: 0.4

ceiling_z: 2.7
wall_defaults: {height: 2.7, thickness: 0.15, material: plaster}

walls:
  # The corridor's long walls run west to east, so `along` is the x of an opening's west edge.
  - points: [[0, 0], [40, 0]]          # south wall
    openings:
      - door: {along: 27.0, width: 1.0}
  - points: [[0, 2.4], [40, 2.4]]      # north wall
    openings:
      - door: {along: 11.0, width: 1.0}
  - points: [[0, 0], [0, 2.4]]         # west end
  - points: [[40, 0], [40, 2.4]]       # east end
    openings:
      - window: {along: 0.7, width: 1.0, sill: 0.9, head: 2.1}
  # A 4 x 3 m room north of the corridor, x 10..14.
  - points: [[10, 2.4], [10, 5.4], [14, 5.4], [14, 2.4]]
  # A 4 x 3 m room south of the corridor, x 26..30.
  - points: [[26, 0], [26, -3], [30, -3], [30, 0]]

boxes:
  - {at: [20.0, 2.25], size: [1.2, 0.1, 0.6], base_z: 0.15}    # a radiator on the north wall
  - {at: [33.0, 0.14], size: [0.2, 0.12, 0.6], base_z: 0.9}    # a fire-hose cabinet
  - {at: [12.0, 4.95], size: [1.6, 0.7, 0.75]}                 # a cupboard in the north room

people:
  - path: [[4, 0.5], [36, 0.5]]
    speed_m_s: 1.3
    loop: false
    start_s: 10

robot:
  start: [1.0, 1.2, 0]
  route:
    speed_m_s: 0.4
    waypoints:
      - [11.5, 1.2]
      - {at: [11.5, 3.9], stop_s: 3}   # into the north room
      - [11.5, 1.2]
      - {at: [38.8, 1.2], stop_s: 3}
      - [1.5, 1.2]
