# expect: 6:25: the region of container 'fridge_door' names an unknown region 'kitchen'
robot: {radius: 0.2, start: [1, 1]}
regions:
  left: {box: [0, 0, 3, 3]}
containers:
  fridge_door: {region: kitchen}
