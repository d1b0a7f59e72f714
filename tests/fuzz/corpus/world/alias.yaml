walls: [&a {points: [[0, 0], [1, 0]]}, *a]
boxes: {at: *a}
