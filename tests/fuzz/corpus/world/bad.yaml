materials: {glass: 2}
walls:
  - points: [[0, 0]]
  - points: [[0, 0], [1, 0]]
    openings: [{door: {along: 0.5, width: 2}}, {gate: {}}]
boxes: [{at: [0, 0], size: [1, -1, 1], colour: red}]
cylinders: [{pilar: {at: [0, 0]}}]
people: [{path: [[0, 0], [0, 0]], speed_m_s: 9}]
robot: {start: [0, 0], route: {waypoints: []}}
