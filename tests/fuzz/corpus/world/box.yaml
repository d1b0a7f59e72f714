# box: a 4 x 3 m room with one box and one pillar, and a short route; the world for fast tests.
# Format: docs/worlds.md. Lengths in metres; angles in degrees where the key says _deg.
name: box
description: A 4 x 3 m room, one box, one pillar, a short route.

materials:
  plaster: 0.7
  cardboard: 0.45
  concrete: 0.35

ceiling_z: 2.5
wall_defaults: {height: 2.5, thickness: 0.1, material: plaster}

walls:
  - points: [[0, 0], [4, 0], [4, 3], [0, 3]]
    closed: true

boxes:
  - {at: [3.2, 2.3], size: [0.6, 0.5, 0.8], yaw_deg: 15, material: cardboard}

cylinders:
  - pillar: {at: [1.0, 2.3], radius: 0.15, material: concrete}  # up to the ceiling

robot:
  start: [0.8, 0.8, 0]
  route:
    speed_m_s: 0.3
    turn_rate_deg_s: 30
    waypoints:
      - {at: [3.0, 0.8], stop_s: 2}
      - [2.2, 1.5]
      - [0.8, 0.8]
