# Options for buildings with several levels (issue 13's garages): each is off by default
# (the Table I worlds run without them), measured in the README ("Known limits").
#   tools/explore run --world garage --detector ada --config config/options/multi-level.yaml --out runs/garage
obstacle_grid:
  levels: true         # a cell holds one level's points: deck 0's floor under deck 1 is no wall there
terrain:
  hit_surfaces: true   # a free voxel that held a hit is a surface where a column has none (thin slabs)
gain:
  hits_occlude: true   # a voxel that held a hit hides what lies behind it (no gain inside parked cars)
