# expect: 6:5: wall 'north' needs a 'thickness' for its points
robot: {radius: 0.2, start: [1, 1]}
regions:
  left: {box: [0, 0, 3, 3]}
walls:
  - name: north
    points: [[0, 3], [3, 3]]
