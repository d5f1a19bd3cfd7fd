# expect: 3:1: invalid YAML
robot: {radius: 0.2, start: [1, 1]
regions:
  left: {box: [0, 0, 3, 3]}
