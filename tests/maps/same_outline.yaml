# expect: 5:21: region 'lounge' has the same outline as region 'left'
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:   {box: [0, 0, 3, 3]}
  lounge: {polygon: [[0, 0], [3, 0], [3, 3], [0, 3]]}
