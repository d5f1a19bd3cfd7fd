# expect: 10:48: leaves 0.3 m between walls; the robot (radius 0.2 m) needs 0.4029 m, 0.103 m more
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:  {box: [0, 0, 3, 3]}
  right: {box: [3, 0, 6, 3]}
walls:
  - {points: [[3, 0], [3, 1]], thickness: 0.1}
  - {points: [[3, 1.3], [3, 3]], thickness: 0.1}
doors:
  middle_door: {joins: [left, right], opening: [[3, 1], [3, 1.3]]}
