# expect: 10:48: the opening of door 'middle_door' touches neither 'left' nor 'right'
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:  {box: [0, 0, 3, 3]}
  right: {box: [3, 0, 6, 3]}
walls:
  - {points: [[3, 0], [3, 1]], thickness: 0.1}
  - {points: [[3, 2], [3, 3]], thickness: 0.1}
doors:
  middle_door: {joins: [left, right], opening: [[9, 1], [9, 2]]}
