name: tiny
description: a floor, a box, a wall with a ramp
bounds: {min: [-10, -10, -1], max: [10, 10, 4]}
start: {x: 0, y: 0, yaw_deg: 90}
items:
  - type: box
    tag: floor
    position: [0, 0, -0.2]
    size: [20, 20, 0.2]
  - type: box
    position: [5, 0, 0]
    size: [1, 2, 1]
  - type: ramp
    position: [-5, 0, 0]
    length: 4
    width: 2
    angle_deg: 10
