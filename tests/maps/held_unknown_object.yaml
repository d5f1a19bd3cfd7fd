# expect: 6:39: container 'fridge_door' holds an unknown object 'beer'
robot: {radius: 0.2, start: [1, 1]}
regions:
  left: {box: [0, 0, 3, 3]}
containers:
  fridge_door: {region: left, holds: [beer]}
