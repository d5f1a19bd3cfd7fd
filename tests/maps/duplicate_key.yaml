# expect: 5:3: duplicate key 'left' in regions (first given on line 4)
robot: {radius: 0.2, start: [1, 1]}
regions:
  left: {box: [0, 0, 3, 3]}
  left: {box: [3, 0, 6, 3]}
