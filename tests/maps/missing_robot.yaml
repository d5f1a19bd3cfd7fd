# expect: 2:1: the floorplan needs the key 'robot'
regions:
  left: {box: [0, 0, 3, 3]}
