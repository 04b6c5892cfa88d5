name: x
bounds: {min: [-10,-10,-1], max: [10,10,4]}
start: {x: 0, y: 0}
items:
  - {type: box, size: [20, 20, 0.2], position: [0, 0, -0.2]}
  - {type: ramp, length: 2, width: 2, angle_deg: 89.99999999999}
