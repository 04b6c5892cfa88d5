name: mesh_world
description: a floor and a scaled OBJ cube
bounds: {min: [-5, -5, -1], max: [5, 5, 3]}
start: {x: 0, y: 0, yaw_deg: 0}
items:
  - {type: box, tag: floor, position: [0, 0, -0.2], size: [10, 10, 0.2]}
  - {type: mesh, file: cube.obj, position: [2, 2, 0], scale: [2, 1, 0.5], yaw_deg: 0}
  - {type: mesh, file: tetra.stl, position: [-3, -3, 0], scale: 2}
