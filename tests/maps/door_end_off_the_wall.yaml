# expect: 10:48: ends at (3, 2), 0.95 m from the nearest wall: the robot (radius 0.2 m) could pass beside the closed door
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:  {box: [0, 0, 3, 3]}
  right: {box: [3, 0, 6, 3]}
walls:
  - {points: [[3, 0], [3, 1]], thickness: 0.1}
  - {points: [[0, 3], [6, 3]], thickness: 0.1}
doors:
  middle_door: {joins: [left, right], opening: [[3, 1], [3, 2]]}
