# expect: 2:29: the robot at its start (1, 1) overlaps furniture 'bed'
robot: {radius: 0.2, start: [1.0, 1.0]}
regions:
  left: {box: [0, 0, 3, 3]}
furniture:
  bed: {box: [0.5, 1.1, 2.5, 2.9]}
