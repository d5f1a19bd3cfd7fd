# expect: 5:16: region 'right' overlaps region 'left' by 1 m^2 without either containing the other
robot: {radius: 0.2, start: [1, 1]}
regions:
  left:  {box: [0, 0, 3, 3]}
  right: {box: [2, 2, 5, 5]}
