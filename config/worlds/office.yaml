# office: a 20 x 15 m office floor, six rooms off a central corridor, with desks, chairs,
# shelves, pillars and four people; the demo's default world. Format: docs/worlds.md.
# Every straight wall runs west to east or south to north from its first point, so an
# opening's `along` is the x (or y) of its west (or south) edge minus the wall's start.
name: office
description: A 20 x 15 m office floor; six rooms off a corridor, desks, chairs, shelves, people.

materials:
  plaster: 0.7        # painted walls
  concrete: 0.35      # outer walls, pillars
  wood: 0.5           # desks, tables, shelves
  fabric: 0.2         # chairs
  metal: 0.3          # cabinets, printers
  whiteboard: 0.85
  cardboard: 0.45
  plant: 0.15
  clothes: 0.25

ceiling_z: 2.8
wall_defaults: {height: 2.8, thickness: 0.12, material: plaster}

walls:
  # Outer walls, 0.3 m concrete, windows at desk height.
  - points: [[0, 0], [20, 0]]
    thickness: 0.3
    material: concrete
    openings:
      - window: {along: 1.5, width: 1.5, sill: 0.9, head: 2.2}
      - window: {along: 4.5, width: 1.5, sill: 0.9, head: 2.2}
      - window: {along: 8.5, width: 1.5, sill: 0.9, head: 2.2}
      - window: {along: 10.8, width: 1.5, sill: 0.9, head: 2.2}
      - window: {along: 14.5, width: 1.5, sill: 0.9, head: 2.2}
      - window: {along: 17.5, width: 1.5, sill: 0.9, head: 2.2}
  - points: [[0, 15], [20, 15]]
    thickness: 0.3
    material: concrete
    openings:
      - window: {along: 1.5, width: 1.5, sill: 0.9, head: 2.2}
      - window: {along: 3.8, width: 1.5, sill: 0.9, head: 2.2}
      - window: {along: 7.5, width: 1.5, sill: 0.9, head: 2.2}
      - window: {along: 11.5, width: 1.5, sill: 0.9, head: 2.2}
  - points: [[0, 0], [0, 15]]
    thickness: 0.3
    material: concrete
    openings:
      - window: {along: 7.0, width: 1.0, sill: 0.9, head: 2.2}   # the corridor's west end
  - points: [[20, 0], [20, 15]]
    thickness: 0.3
    material: concrete

  # The corridor, y 6.5 .. 8.5, doors into every room.
  - points: [[0, 6.5], [20, 6.5]]
    openings:
      - door: {along: 3.0, width: 1.0}    # S1 office
      - door: {along: 9.5, width: 1.0}    # S2 meeting room
      - door: {along: 16.5, width: 1.0}   # S3 office
  - points: [[0, 8.5], [20, 8.5]]
    openings:
      - door: {along: 2.5, width: 1.0}    # N1 meeting room
      - door: {along: 9.5, width: 1.0}    # N2 open-plan office
      - door: {along: 12.6, width: 1.0}   # N2, second door
      - door: {along: 16.5, width: 1.0}   # N3 store

  # Partitions between the rooms.
  - points: [[7, 0], [7, 6.5]]
    openings:
      - door: {along: 1.0, width: 0.9}    # S1 <-> S2
  - points: [[13, 0], [13, 6.5]]
  - points: [[6, 8.5], [6, 15]]
  - points: [[14, 8.5], [14, 15]]

furniture:
  # S1 office (x 0..7, y 0..6.5): two desks at the south wall, shelves on the side walls.
  - desk: {at: [1.8, 0.7], yaw_deg: 180, material: wood}
  - chair: {at: [1.8, 1.5], material: fabric}
  - desk: {at: [5.2, 0.7], yaw_deg: 180, material: wood}
  - chair: {at: [5.2, 1.5], material: fabric}
  - shelf: {at: [0.37, 4.5], yaw_deg: 90, material: wood}
  - shelf: {at: [6.7, 4.5], yaw_deg: -90, boards: 4, back: true, material: wood}

  # S2 meeting room (x 7..13, y 0..6.5): a table with six chairs.
  - table: {at: [10.0, 3.3], size: [2.4, 1.2, 0.75], material: wood}
  - chair: {at: [9.2, 2.35], yaw_deg: 180, material: fabric}
  - chair: {at: [10.8, 2.35], yaw_deg: 180, material: fabric}
  - chair: {at: [9.2, 4.25], material: fabric}
  - chair: {at: [10.8, 4.25], material: fabric}
  - chair: {at: [8.45, 3.3], yaw_deg: 90, material: fabric}
  - chair: {at: [11.55, 3.3], yaw_deg: -90, material: fabric}

  # S3 office (x 13..20, y 0..6.5).
  - desk: {at: [19.4, 2.0], yaw_deg: -90, material: wood}
  - chair: {at: [18.55, 2.0], yaw_deg: 90, material: fabric}
  - desk: {at: [14.6, 1.0], yaw_deg: 180, material: wood}
  - chair: {at: [14.6, 1.8], material: fabric}

  # N1 meeting room (x 0..6, y 8.5..15).
  - table: {at: [3.0, 11.8], size: [2.0, 1.0, 0.75], material: wood}
  - chair: {at: [2.5, 10.9], yaw_deg: 180, material: fabric}
  - chair: {at: [3.5, 10.9], yaw_deg: 180, material: fabric}
  - chair: {at: [2.5, 12.7], material: fabric}
  - chair: {at: [3.5, 12.7], material: fabric}
  - shelf: {at: [1.5, 14.6], size: [1.0, 0.4, 1.2], boards: 3, material: wood}

  # N2 open-plan office (x 6..14, y 8.5..15): two rows of desks.
  - desk: {at: [7.5, 14.2], material: wood}
  - chair: {at: [7.5, 13.35], yaw_deg: 180, material: fabric}
  - desk: {at: [9.5, 14.2], material: wood}
  - chair: {at: [9.5, 13.35], yaw_deg: 180, material: fabric}
  - desk: {at: [7.5, 10.0], yaw_deg: 180, material: wood}
  - chair: {at: [7.5, 10.85], material: fabric}

  # N3 store (x 14..20, y 8.5..15): three rows of open shelves, an aisle at the east end.
  - shelf: {at: [15.0, 11.3], material: wood}
  - shelf: {at: [16.0, 11.3], material: wood}
  - shelf: {at: [17.0, 11.3], material: wood}
  - shelf: {at: [18.0, 11.3], material: wood}
  - shelf: {at: [15.0, 13.0], material: wood}
  - shelf: {at: [16.0, 13.0], material: wood}
  - shelf: {at: [17.0, 13.0], material: wood}
  - shelf: {at: [18.0, 13.0], material: wood}
  - shelf: {at: [15.0, 14.6], size: [1.0, 0.4, 2.2], boards: 6, material: wood}
  - shelf: {at: [16.0, 14.6], size: [1.0, 0.4, 2.2], boards: 6, material: wood}
  - shelf: {at: [17.0, 14.6], size: [1.0, 0.4, 2.2], boards: 6, material: wood}
  - shelf: {at: [18.0, 14.6], size: [1.0, 0.4, 2.2], boards: 6, material: wood}

boxes:
  - {at: [12.9, 3.3], size: [0.02, 1.8, 1.2], base_z: 0.9, material: whiteboard}  # S2
  - {at: [13.5, 5.0], size: [0.8, 1.2, 1.2], material: metal}      # S3 cabinet
  - {at: [18.5, 5.6], size: [0.6, 0.5, 1.0], material: metal}      # S3 printer
  - {at: [13.5, 14.4], size: [0.6, 0.5, 1.0], material: metal}     # N2 printer
  - {at: [15.2, 9.4], size: [0.6, 0.4, 0.4], yaw_deg: 10, material: cardboard}  # N3
  - {at: [19.2, 9.3], size: [0.6, 0.6, 0.5], material: cardboard}  # N3

cylinders:
  - pillar: {at: [8.5, 12.2], radius: 0.2, material: concrete}    # N2, floor to ceiling
  - pillar: {at: [12.0, 12.2], radius: 0.2, material: concrete}
  - pillar: {at: [6.5, 12.0], radius: 0.25, height: 1.2, material: plant}  # a potted plant

people:
  - path: [[7.7, 1.2], [12.3, 1.2], [12.3, 5.6], [7.7, 5.6]]   # S2, round the table
    speed_m_s: 1.0
    material: clothes
  - path: [[1.0, 9.5], [5.0, 9.5], [5.0, 14.0]]               # N1
    speed_m_s: 1.1
    loop: false
    start_s: 3
    material: clothes
  - path: [[10.8, 13.5], [12.9, 13.5]]                        # N2, at the printer
    speed_m_s: 1.0
    loop: false
    material: clothes
  - path: [[5.0, 6.9], [15.0, 6.9]]                           # the corridor's south side
    speed_m_s: 1.4
    loop: false
    start_s: 20
    material: clothes

robot:
  start: [1.5, 7.6, 0]
  route:
    speed_m_s: 0.4
    turn_rate_deg_s: 35
    waypoints:
      - [3.5, 7.6]
      - {at: [3.5, 3.5], stop_s: 3}     # S1
      - [3.5, 7.6]
      - [10.0, 7.6]
      - {at: [10.0, 11.0], stop_s: 3}   # N2, in by its first door
      - [13.1, 11.0]
      - [13.1, 7.6]                     # out by its second
      - [17.0, 7.6]
      - {at: [17.0, 10.0], stop_s: 3}   # N3
      - [17.0, 7.6]
      - {at: [17.0, 3.5], stop_s: 3}    # S3
      - [17.0, 7.6]
      - [1.5, 7.6]
