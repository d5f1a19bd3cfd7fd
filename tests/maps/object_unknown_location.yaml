# expect: 6:14: object 'beer' is in an unknown region or container 'fridge_door'
robot: {radius: 0.2, start: [1, 1]}
regions:
  left: {box: [0, 0, 3, 3]}
objects:
  beer: {in: fridge_door}
