# One file for issue 13's buildings: the narrow-doors and multi-level files together,
# and the four settings their union needed (measured in the README, "Known limits"). Each
# key is off by default (the Table I worlds run without them).
#   tools/explore run --world office --detector ada --config config/options/buildings.yaml --out runs/office
# From narrow-doors.yaml (0.8-0.9 m doors):
obstacle_grid:
  walls: points        # walls where their LiDAR points are, not their 0.1 m cells / 0.3 m columns
  levels: 1.5          # (multi-level) a cell holds one level's points: deck 0's floor under deck 1 is no wall there
  raised: 0.2          # a chair's top seen 0.4 m above the floor beside it is an obstacle, its faces unseen
                       # (office, DSVP seed 1, with both files: a corner hit such a chair turning in place)
terrain:
  body_margin: 0       # the 0.6 m body itself along edges: 0.1 m a side in an 0.8 m door
  fine_steps: true     # chairs, desks and the floor beside them left to their LiDAR points, as walls are
  # From multi-level.yaml (ramps, decks, slopes):
  follow_ground: 4     # the view follows the ground up ramps and slopes past its 1.5 m band
  hit_surfaces: true   # a free voxel that held a hit is a surface where a column has none (thin slabs)
  follow_unseen: true  # the follow takes those within a step, and leaves ground it cannot see unknown
  follow_unseen_cars: none # no car rule (multi-level.yaml says why)
gain:
  z_minus: 0.75        # (multi-level) the gain's band reaches down to the ground: a deck's unseen floor counts
safety:
  side_clearance: 0.03 # beside the body 3 cm count as the clearance (0.1 m ahead and behind)
  stop_turning: true   # a forced stop brakes with the turn that keeps the largest gap, not straight
  lean: true           # the body leans with a slope: its top stands 0.137 m downhill at 20 deg
                       # (hillside, Ada seed 3, with both files: the top touched a trunk the footprint cleared)
  gentle_turns: true   # a quarter and an eighth of a refused turn are offered too (decks, DSVP seed 1:
                       # beside a parapet every full turn from rest, a pivot, swung the tail into it)
planner:
  centre_shift: 0.4    # waypoints move to the middle of doors and corridors, turns where they fit
  turn_clearance: 0.53 # no turn in place nearer a wall than the safety layer allows (0.42 m + 0.1 m)
  door_runs: true      # a refused edge through a door is replaced by a straight run along its axis
  recovery_flip: true  # a wedge recovery that got nowhere drives the other way next
  retry_when_unreachable: true  # abandoned goals are retried once no open frontier is reachable
  climb_first: 0.6     # frontiers 0.6 m above the highest point stood at come first (garage, seed 1:
                       # deck 0's cars and parapets kept local frontiers to the end, the ramp's never chosen)
  climb_from: highest  # above the highest point of the run, not the robot's now (README measures both)
rrt:
  edge_check: view     # not DSVP's 0.5 m box over known free voxels (narrow-doors.yaml says why)
