# expect: 6:23: object 'cup' is at (5, 1), outside its region 'left'
robot: {radius: 0.2, start: [1, 1]}
regions:
  left: {box: [0, 0, 3, 3]}
objects:
  cup: {in: left, at: [5, 1]}
