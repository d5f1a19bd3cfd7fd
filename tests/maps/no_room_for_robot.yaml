# expect: 5:3: region 'closet' has no free space for the robot (radius 0.2 m)
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:   {box: [0, 0, 3, 3]}
  closet: {box: [3, 0, 3.5, 3]}
walls:
  - {points: [[3, 0], [3, 3]], thickness: 0.1}
  - {points: [[3.5, 0], [3.5, 3]], thickness: 0.1}
