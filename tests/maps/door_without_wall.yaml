# expect: 7:48: has no wall around it: closed, it would block nothing
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:  {box: [0, 0, 3, 3]}
  right: {box: [3, 0, 6, 3]}
doors:
  middle_door: {joins: [left, right], opening: [[3, 1], [3, 2]]}
