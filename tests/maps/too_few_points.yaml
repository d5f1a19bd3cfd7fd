# expect: 5:14: at least 3 points are needed, got 2
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:
    polygon: [[0, 0], [3, 0]]
