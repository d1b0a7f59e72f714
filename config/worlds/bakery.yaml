# bakery: a former industrial bakery, ~30 x 30 m (the setting of paper 001, §IV): a big hall and
# five rooms with steps between them, pipes and electrical installations on the walls and the
# ceiling, machines, racks and six people walking. Format: docs/worlds.md.
# Every straight wall runs west to east or south to north from its first point, so an opening's
# `along` is the x (or y) of its west (or south) edge minus the wall's start.
#
#   y 30 +-----------+-----------+---------------+
#        | N1 packing| N2 store  | R3 cold store |   floors: hall 0, R1 0.12, R2 0,
#        |   z 0.08  |  z 0.15   |    z 0.10     |           R3 0.10, N1 0.08, N2 0.15
#   y 18 +-----------+-----------+---------------+ y 20
#        |                       | R2 ovens 0    |
#        |        hall  z 0      +---------------+ y 10
#        |                       | R1 dough 0.12 |
#   y  0 +-----------------------+---------------+
#        x 0                    x 18            x 30
name: bakery
description: A 30 x 30 m former industrial bakery; a hall and five rooms with steps, pipes, six people.

materials:
  concrete: 0.35
  tiles: 0.6          # the white-tiled production rooms
  steel: 0.3          # machines, pipes, ovens
  galvanised: 0.5     # cable trays, ducts
  painted_metal: 0.4  # switch cabinets
  wood: 0.5
  cardboard: 0.45
  rubber: 0.05        # black hoses
  clothes: 0.25

ceiling_z: 4.0
wall_defaults: {height: 4.0, thickness: 0.2, material: concrete}

floors:
  - {rect: [0, 0, 18, 18], z: 0.0}        # hall
  - {rect: [18, 0, 30, 10], z: 0.12}      # R1 dough room
  - {rect: [18, 10, 30, 20], z: 0.0}      # R2 oven room, level with the hall
  - {rect: [18, 20, 30, 30], z: 0.10}     # R3 cold store
  - {rect: [0, 18, 9, 30], z: 0.08}       # N1 packing
  - {rect: [9, 18, 18, 30], z: 0.15}      # N2 store

walls:
  # Outer walls, high industrial windows.
  - points: [[0, 0], [30, 0]]
    thickness: 0.3
    openings:
      - window: {along: 2.0, width: 2.0, sill: 2.0, head: 3.2}
      - window: {along: 7.0, width: 2.0, sill: 2.0, head: 3.2}
      - window: {along: 12.0, width: 2.0, sill: 2.0, head: 3.2}
      - window: {along: 21.0, width: 2.0, sill: 2.0, head: 3.2}
      - window: {along: 26.0, width: 2.0, sill: 2.0, head: 3.2}
  - points: [[30, 0], [30, 30]]
    thickness: 0.3
    openings:
      - window: {along: 3.0, width: 2.0, sill: 2.0, head: 3.2}
      - window: {along: 23.0, width: 2.0, sill: 2.0, head: 3.2}
  - points: [[0, 30], [30, 30]]
    thickness: 0.3
    openings:
      - window: {along: 3.0, width: 2.0, sill: 2.0, head: 3.2}
      - window: {along: 13.0, width: 2.0, sill: 2.0, head: 3.2}
  - points: [[0, 0], [0, 30]]
    thickness: 0.3
    openings:
      - window: {along: 6.0, width: 2.0, sill: 2.0, head: 3.2}
      - window: {along: 24.0, width: 2.0, sill: 2.0, head: 3.2}

  # The hall's east wall, on into R3: doors to R1, R2 and (from N2) R3.
  - points: [[18, 0], [18, 30]]
    material: tiles
    openings:
      - door: {along: 4.0, width: 1.4, head: 2.4}    # hall <-> R1
      - door: {along: 14.0, width: 1.4, head: 2.4}   # hall <-> R2
      - door: {along: 24.0, width: 1.4, head: 2.4}   # N2 <-> R3
  # The hall's north wall.
  - points: [[0, 18], [18, 18]]
    openings:
      - door: {along: 4.0, width: 1.4, head: 2.4}    # hall <-> N1
      - door: {along: 13.0, width: 1.4, head: 2.4}   # hall <-> N2
      - window: {along: 8.0, width: 2.5, sill: 1.2, head: 2.4}  # a serving hatch
  - points: [[18, 10], [30, 10]]
    material: tiles
    openings:
      - door: {along: 6.0, width: 1.4, head: 2.4}    # R1 <-> R2
  - points: [[18, 20], [30, 20]]
    material: tiles
    openings:
      - door: {along: 8.0, width: 1.2, head: 2.2}    # R2 <-> R3
  - points: [[9, 18], [9, 30]]
    openings:
      - door: {along: 6.0, width: 1.2, head: 2.2}    # N1 <-> N2

cylinders:
  # The hall's columns.
  - pillar: {at: [6, 6], radius: 0.25}
  - pillar: {at: [12, 6], radius: 0.25}
  - pillar: {at: [6, 12], radius: 0.25}
  - pillar: {at: [12, 12], radius: 0.25}
  # Pipes along the hall's walls (a water main, a steam line, a hose), 0.2..0.4 m off the face.
  - pipe: {from: [0.5, 0.4, 3.2], to: [17.6, 0.4, 3.2], radius: 0.08, material: steel}
  - pipe: {from: [0.5, 0.5, 3.5], to: [17.6, 0.5, 3.5], radius: 0.05, material: steel}
  - pipe: {from: [0.4, 0.5, 2.8], to: [0.4, 17.6, 2.8], radius: 0.1, material: steel}
  - pipe: {from: [0.3, 0.5, 1.1], to: [0.3, 2.5, 1.1], radius: 0.03, material: rubber}
  # Pipes under the ceiling across the hall, and drops down the walls to the machines.
  - pipe: {from: [0.3, 6.0, 3.75], to: [17.7, 6.0, 3.75], radius: 0.15, material: steel}
  - pipe: {from: [0.3, 12.0, 3.8], to: [17.7, 12.0, 3.8], radius: 0.1, material: steel}
  - pipe: {from: [9.0, 0.3, 3.6], to: [9.0, 17.7, 3.6], radius: 0.06, material: steel}
  - pipe: {from: [17.6, 8.0, 0.05], to: [17.6, 8.0, 3.9], radius: 0.06, material: steel}
  - pipe: {from: [17.6, 8.4, 0.3], to: [17.6, 8.4, 3.9], radius: 0.04, material: steel}
  - pipe: {from: [0.4, 15.0, 0.1], to: [0.4, 15.0, 2.8], radius: 0.08, material: steel}
  # R1 and R2: steam and exhaust pipes on the tiled walls and over the ovens.
  - pipe: {from: [18.4, 0.5, 3.0], to: [29.6, 0.5, 3.0], radius: 0.08, material: steel}
  - pipe: {from: [18.4, 9.6, 2.6], to: [29.6, 9.6, 2.6], radius: 0.05, material: steel}
  - pipe: {from: [22.0, 18.6, 2.5], to: [22.0, 18.6, 4.0], radius: 0.25, material: steel}
  - pipe: {from: [25.0, 18.6, 2.5], to: [25.0, 18.6, 4.0], radius: 0.25, material: steel}
  - pipe: {from: [18.4, 19.5, 3.4], to: [29.6, 19.5, 3.4], radius: 0.12, material: steel}
  # N1 and N2: a sprinkler line and a downpipe.
  - pipe: {from: [0.4, 24.0, 3.7], to: [17.6, 24.0, 3.7], radius: 0.05, material: steel}
  - pipe: {from: [8.7, 29.6, 0.2], to: [8.7, 29.6, 3.9], radius: 0.07, material: steel}
  # R3: refrigerant lines.
  - pipe: {from: [18.4, 29.5, 3.2], to: [29.6, 29.5, 3.2], radius: 0.04, material: steel}
  - pipe: {from: [18.4, 29.4, 3.3], to: [29.6, 29.4, 3.3], radius: 0.04, material: steel}

boxes:
  # Electrical installations: switch cabinets on the floor, junction boxes and cable trays high.
  - {at: [0.4, 4.0], size: [0.5, 1.2, 2.0], material: painted_metal}
  - {at: [0.4, 5.3], size: [0.5, 0.8, 2.0], material: painted_metal}
  - {at: [0.25, 9.0], size: [0.2, 0.4, 0.5], base_z: 1.8, material: painted_metal}
  - {at: [0.25, 11.0], size: [0.2, 0.3, 0.3], base_z: 1.5, material: painted_metal}
  - {at: [17.8, 2.0], size: [0.2, 0.6, 0.8], base_z: 1.4, material: painted_metal}
  - {at: [9.0, 9.0], size: [17.4, 0.3, 0.06], base_z: 3.55, material: galvanised}
  - {at: [9.0, 1.0], size: [17.4, 0.3, 0.06], base_z: 2.9, material: galvanised}
  - {at: [9.0, 3.0], size: [17.4, 0.6, 0.4], base_z: 3.45, material: galvanised}  # a duct
  - {at: [24.0, 5.0], size: [11.4, 0.3, 0.06], base_z: 3.4, material: galvanised}
  # Hall machines: kneaders, a divider, dough troughs, pallets with loads.
  - {at: [9.0, 5.2], size: [1.6, 1.2, 1.4], material: steel}
  - {at: [4.9, 9.0], size: [1.2, 1.0, 1.6], yaw_deg: 10, material: steel}
  - {at: [14.5, 9.0], size: [1.2, 0.8, 0.9], material: steel}
  - {at: [14.5, 6.8], size: [1.2, 0.8, 0.9], yaw_deg: -8, material: steel}
  - {at: [16.8, 1.2], size: [1.2, 0.8, 0.15], material: wood}
  - {at: [16.8, 1.2], size: [1.1, 0.7, 1.0], base_z: 0.15, material: cardboard}
  - {at: [1.8, 16.6], size: [1.2, 0.8, 0.15], material: wood}
  # R1: a proofing cabinet; R2: two deck ovens and a rack trolley; R3: a cooling unit.
  - {at: [29.3, 2.0], size: [0.6, 1.4, 2.0], material: steel}
  - {at: [22.0, 18.6], size: [2.5, 2.0, 2.3], material: steel}
  - {at: [25.0, 18.6], size: [2.5, 2.0, 2.3], material: steel}
  - {at: [29.1, 14.0], size: [0.6, 0.8, 1.8], material: steel}
  - {at: [29.2, 25.0], size: [1.0, 3.0, 2.2], material: steel}
  # N1: a conveyor and cartons; N2: cartons between the racks.
  - {at: [6.5, 26.0], size: [0.8, 4.0, 0.9], material: rubber}
  - {at: [2.0, 28.5], size: [0.8, 0.6, 0.6], yaw_deg: 20, material: cardboard}
  - {at: [10.0, 19.0], size: [0.6, 0.6, 0.5], material: cardboard}

furniture:
  # Hall: work tables, racks along the west wall.
  - table: {at: [9.0, 13.2], size: [2.4, 1.0, 0.9], leg: 0.06, material: steel}
  - table: {at: [12.5, 16.4], size: [2.0, 0.8, 0.9], material: steel}
  - shelf: {at: [0.5, 13.5], size: [1.5, 0.5, 2.2], yaw_deg: 90, boards: 5, material: steel}
  - shelf: {at: [0.5, 17.0], size: [1.5, 0.5, 2.2], yaw_deg: 90, boards: 5, material: steel}
  # R1: two work tables.
  - table: {at: [21.5, 8.0], size: [2.0, 0.9, 0.9], material: steel}
  - table: {at: [28.0, 7.0], size: [2.0, 0.9, 0.9], material: steel}
  # R3: racks of crates.
  - shelf: {at: [21.0, 23.0], size: [2.0, 0.6, 2.0], boards: 4, material: steel}
  - shelf: {at: [21.0, 26.0], size: [2.0, 0.6, 2.0], boards: 4, material: steel}
  - shelf: {at: [24.5, 26.0], size: [2.0, 0.6, 2.0], boards: 4, material: steel}
  # N1: packing tables and a chair.
  - table: {at: [2.0, 25.0], size: [1.8, 0.9, 0.9], material: wood}
  - chair: {at: [2.0, 24.2], yaw_deg: 180, material: wood}
  # N2: storage racks.
  - shelf: {at: [17.4, 21.0], size: [2.0, 0.6, 2.4], yaw_deg: -90, boards: 5, material: steel}
  - shelf: {at: [17.4, 27.5], size: [2.0, 0.6, 2.4], yaw_deg: -90, boards: 5, material: steel}
  - shelf: {at: [13.5, 29.4], size: [3.0, 0.6, 2.4], boards: 5, material: steel}

people:
  - path: [[7.2, 7.5], [10.8, 7.5], [10.8, 10.5], [7.2, 10.5]]   # hall, between the columns
    speed_m_s: 1.2
    material: clothes
  - path: [[16.5, 10.5], [16.5, 14.0]]                          # hall, by the troughs
    speed_m_s: 1.0
    loop: false
    start_s: 4
    material: clothes
  - path: [[1.5, 6.5], [1.5, 11.5]]                             # hall, by the cabinets
    speed_m_s: 1.1
    loop: false
    start_s: 8
    material: clothes
  - path: [[20.0, 1.6], [27.8, 1.6], [27.8, 3.0], [20.0, 3.0]]   # R1
    speed_m_s: 1.3
    material: clothes
  - path: [[27.5, 11.5], [27.5, 17.0]]                          # R2
    speed_m_s: 1.3
    loop: false
    material: clothes
  - path: [[11.0, 21.0], [15.5, 21.0], [15.5, 28.0], [11.0, 28.0]]  # N2
    speed_m_s: 1.4
    start_s: 5
    material: clothes

robot:
  start: [3.0, 3.0, 0]
  route:
    speed_m_s: 0.3
    turn_rate_deg_s: 30
    waypoints:
      - [15.0, 3.0]
      - [15.0, 4.7]
      - [21.0, 4.7]                     # up the step into R1
      - {at: [24.7, 4.7], stop_s: 5}
      - [24.7, 13.0]                    # down into R2
      - {at: [21.0, 14.7], stop_s: 5}
      - [15.0, 14.7]                    # into the hall, level
      - [4.7, 14.7]
      - {at: [4.7, 22.0], stop_s: 5}    # up into N1
      - [4.7, 14.7]
      - [3.0, 12.0]
      - [3.0, 3.0]
