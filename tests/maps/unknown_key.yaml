# expect: 4:29: unknown key 'colour' in region 'left'
robot: {radius: 0.2, start: [1, 1]}
regions:
  left: {box: [0, 0, 3, 3], colour: red}
