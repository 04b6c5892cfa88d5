# Options for buildings with several levels and for steep ground (issue 13's garages and
# hillside): each is off by default (the Table I worlds run without them), measured in the
# README ("Known limits").
#   tools/explore run --world decks --detector dsvp --config config/options/multi-level.yaml --out runs/decks
obstacle_grid:
  levels: 1.5          # a cell holds one level's points: deck 0's floor under deck 1 is no wall there
terrain:
  follow_ground: 4     # the view follows the ground up ramps and slopes past its 1.5 m band
  hit_surfaces: true   # a free voxel that held a hit is a surface where a column has none (thin slabs)
  follow_unseen: true  # the follow takes those within a step, and leaves ground it cannot see unknown
  follow_unseen_cars: none # no car rule: from the ground's voxel it took 20 deg slopes for cars
                           # (hillside), from the voxel above it lost the garage's climbs (README)
gain:
  z_minus: 0.75        # the gain's band reaches down to the ground (DSVP's kRangeZMinus is 0.4):
                       # a deck's unseen floor beyond a ramp's crest counts
planner:
  recovery_flip: true  # a wedge recovery that got nowhere (reverse held beside a ramp's wall) drives forward next
  retry_when_unreachable: true  # abandoned goals are retried once no open frontier is reachable
