# An L-shaped room with a closet in the notch. The L's centroid, (2.2, 2.2),
# lies in the closet, not in the L: a test map for non-convex regions.
#
#   y=6 +----+
#       |    |
#   y=4 | L  +----+
#       |    |clo-|     (x 4..6, y 2..6 and x 2..4, y 4..6: outside every region)
#   y=2 |    +door+----+
#       |              |
#   y=0 +--------------+
#      x=0  x=2  x=4  x=6
name: lshape
units: m

robot:
  radius: 0.2
  speed: 0.5
  start: [1.0, 1.0]

regions:
  lroom:
    polygon: [[0, 0], [6, 0], [6, 2], [2, 2], [2, 6], [0, 6]]
  closet: {box: [2, 2, 4, 4]}

walls:
  # around the L, leaving the closet door gap at x 2.8-3.6 on y = 2
  - name: outline
    points: [[3.6, 2], [6, 2], [6, 0], [0, 0], [0, 6], [2, 6], [2, 2], [2.8, 2]]
    thickness: 0.1
  - {name: closet_walls, points: [[4, 2], [4, 4], [2, 4]], thickness: 0.1}

furniture:
  shelf: {box: [0.1, 4.5, 0.6, 5.9]}

doors:
  closet_door:
    joins: [lroom, closet]
    opening: [[2.8, 2], [3.6, 2]]
    initially: closed

objects:
  broom: {in: closet, at: [3.0, 3.5]}
