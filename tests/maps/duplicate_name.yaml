# expect: 10:3: the name 'right' is already used by region 'right' on line 5
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:  {box: [0, 0, 3, 3]}
  right: {box: [3, 0, 6, 3]}
walls:
  - {points: [[3, 0], [3, 1]], thickness: 0.1}
  - {points: [[3, 2], [3, 3]], thickness: 0.1}
doors:
  right: {joins: [left, right], opening: [[3, 1], [3, 2]]}
