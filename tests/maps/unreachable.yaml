# expect: 5:3: region 'right' cannot be reached from the robot's start in 'left'
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:  {box: [0, 0, 3, 3]}
  right: {box: [3, 0, 6, 3]}
walls:
  # a gap of 0.3 m: narrower than the robot, so no open passage
  - {points: [[3, 0], [3, 1]], thickness: 0.1}
  - {points: [[3, 1.3], [3, 3]], thickness: 0.1}
