# expect: 10:48: the robot (radius 0.2 m) cannot pass the opening of door 'middle_door': 'cabinet' too close to it
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:  {box: [0, 0, 3, 3]}
  right: {box: [3, 0, 6, 3]}
walls:
  - {points: [[3, 0], [3, 1]], thickness: 0.1}
  - {points: [[3, 2], [3, 3]], thickness: 0.1}
doors:
  middle_door: {joins: [left, right], opening: [[3, 1], [3, 2]]}
furniture:
  cabinet: {box: [3.1, 0.9, 3.6, 2.1]}
