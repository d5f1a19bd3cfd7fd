# expect: 4:1: expected ',' or '}'
# hint: while parsing a flow mapping that starts at line 3, column 8
robot: {radius: 0.2, start: [1, 1]
regions:
  left: {box: [0, 0, 3, 3]}
