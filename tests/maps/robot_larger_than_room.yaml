# expect: 4:3: the robot (radius 1000 m) does not fit in region 'room'
robot: {radius: 1000, start: [1, 1]}
regions:
  room: {box: [0, 0, 2, 2]}
