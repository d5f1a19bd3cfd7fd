# expect: 6:5: unknown key 'polygn' in region 'left'
# hint: did you mean 'polygon'?
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:
    polygn: [[0, 0], [3, 0], [3, 3]]
