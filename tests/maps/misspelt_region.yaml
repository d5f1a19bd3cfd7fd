# expect: 7:25: the region of container 'fridge_door' names an unknown region 'kitchn'
# hint: did you mean 'kitchen'?
robot: {radius: 0.2, start: [1, 1]}
regions:
  kitchen: {box: [0, 0, 3, 3]}
containers:
  fridge_door: {region: kitchn}
