materials: {plaster: 0.7, steel: {reflectivity: 0.3}}
ceiling_z: 3
wall_defaults: {height: 3, thickness: 0.2, material: plaster}
floors:
  - {rect: [0, 0, 4, 4], z: 0.1}
  - {polygon: [[4, 0], [8, 0], [8, 4]], z: -0.05}
walls:
  - points: [[0, 0], [8, 0], [8, 4], [0, 4]]
    closed: true
    openings:
      - door: {along: 1, width: 0.9, head: 2}
      - window: {along: 9, width: 1, sill: 1, head: 2}
boxes:
  - {at: [2, 2], size: [0.5, 0.5, 0.5], yaw_deg: 30, base_z: 0.2, material: steel}
cylinders:
  - pillar: {at: [6, 2], radius: 0.2}
  - pipe: {from: [0.3, 0.3, 2.5], to: [7.7, 0.3, 2.5], radius: 0.05}
furniture:
  - table: {at: [3, 3], size: [1, 0.6, 0.7], top: 0.03, leg: 0.05}
  - desk: {at: [5, 3], yaw_deg: 90, panel: 0.3}
  - chair: {at: [5, 2], seat: 0.45, leg: 0.03}
  - shelf: {at: [7, 3], boards: 4, board: 0.02, post: 0.04, back: true}
people:
  - {path: [[1, 1], [3, 1]], speed_m_s: 1.2, start_s: 1, loop: false, radius: 0.25, height: 1.7}
robot:
  start: [1, 2, 45]
  route:
    speed_m_s: 0.4
    turn_rate_deg_s: 30
    loop: true
    waypoints: [[2, 2], {at: [3, 2], stop_s: 1}]
