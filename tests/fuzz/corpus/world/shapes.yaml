name: shapes
bounds: {min: [-20, -20, -1], max: [20, 20, 8]}
start: {x: 0, y: 0, yaw_deg: 45}
items:
  - {type: heightfield, tag: ground, size: [40, 40], cell: 2, procedural: {seed: 3, amplitude: 1, wavelength: 20, octaves: 2, max_slope_deg: 10}}
  - {type: cylinder, tag: tree, position: [5, 5, -0.2], radius: 0.3, height: 4, segments: 8, ground_relative: true}
  - {type: ramp, position: [-8, 0, 0], length: 6, width: 2, angle_deg: 12, ground_relative: true}
  - {type: slab, position: [10, -10, 5], size: [8, 8], thickness: 0.3, holes: [{min: [-1, -1], max: [1, 1]}]}
  - {type: box, position: [-10, 10, 0], size: [2, 2, 2], yaw_deg: 30, pitch_deg: 5, roll_deg: 5, ground_relative: true}
  - {type: heightfield, position: [15, 15, 0.5], size: [2, 2], cell: 1, heights: [[0, 0, 0], [0, 1, 0], [0, 0, 0]]}
