# expect: 6:14: not a valid polygon: self-intersection at (1.5, 1.5)
robot: {radius: 0.2, start: [0.5, 1.5]}
regions:
  left: {box: [-1, 0, 0, 3]}
  bowtie:
    polygon: [[0, 0], [3, 3], [3, 0], [0, 3]]
