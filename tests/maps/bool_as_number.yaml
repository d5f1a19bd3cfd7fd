# expect: 4:22: must be a number, not true or false
robot: {radius: 0.2, start: [1, 1]}
regions:
  left: {box: [0, 0, yes, 3]}
