# Options for buildings with several levels and for steep ground (issue 13's garages and
# hillside): each is off by default (the Table I worlds run without them), measured in the
# README ("Known limits").
#   tools/explore run --world decks --detector dsvp --config config/options/multi-level.yaml --out runs/decks
obstacle_grid:
  levels: 1.5          # a cell holds one level's points: deck 0's floor under deck 1 is no wall there
terrain:
  follow_ground: 4     # the view follows the ground up ramps and slopes past its 1.5 m band
  hit_surfaces: true   # a free voxel that held a hit is a surface where a column has none (thin slabs)
