# expect: 10:31: names an unknown region 'garage'
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:  {box: [0, 0, 3, 3]}
  right: {box: [3, 0, 6, 3]}
walls:
  - {points: [[3, 0], [3, 1]], thickness: 0.1}
  - {points: [[3, 2], [3, 3]], thickness: 0.1}
doors:
  middle_door: {joins: [left, garage], opening: [[3, 1], [3, 2]]}
