# expect: 7:3: the container name 'fridge_open' is taken by the open state of container 'fridge'
robot: {radius: 0.2, start: [1, 1]}
regions:
  kitchen: {box: [0, 0, 3, 3]}
containers:
  fridge: {region: kitchen}
  fridge_open: {region: kitchen}
