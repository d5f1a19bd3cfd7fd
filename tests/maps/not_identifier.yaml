# expect: 4:3: region name 'living room' is not an identifier
robot: {radius: 0.2, start: [1, 1]}
regions:
  living room: {box: [0, 0, 3, 3]}
