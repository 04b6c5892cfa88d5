name: x
bounds: {min: [-1e300,-10,-1], max: [10,10,4]}
start: {x: 0, y: 0}
items:
  - {type: box, size: [20, 20, 0.2], position: [0, 0, -0.2]}
