name: bad_box_size
bounds: {min: [-5, -5, -1], max: [5, 5, 3]}
start: {x: 0, y: 0}
items:
  - {type: box, position: [0, 0, -0.2], size: [10, 10, 0.2]}
  - {type: box, position: [3, 3, 0], size: [1, 1, 1]}
  - {type: cylinder, position: [-3, 3, 0], radius: 0.3, height: 2}
  - {type: box, position: [3, -3, 0], size: [1, -2, 1]}
