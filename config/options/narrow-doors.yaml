# Options for buildings with 0.8-0.9 m doors (issue 13's office): each is off by default
# (the Table I worlds run without them), measured in the README ("Known limits").
#   tools/explore run --world office --detector dsvp --config config/options/narrow-doors.yaml --out runs/office
obstacle_grid:
  walls: points        # walls where their LiDAR points are, not their 0.1 m cells / 0.3 m columns
terrain:
  body_margin: 0       # the 0.6 m body itself along edges: 0.1 m a side in an 0.8 m door
  fine_steps: true     # chairs, desks and the floor beside them left to their LiDAR points, as walls are
safety:
  side_clearance: 0.03 # beside the body 3 cm count as the clearance (0.1 m ahead and behind)
  stop_turning: true   # a forced stop brakes with the turn that keeps the largest gap, not straight
planner:
  centre_shift: 0.4    # waypoints move to the middle of doors and corridors, turns where they fit
  turn_clearance: 0.53 # no turn in place nearer a wall than the safety layer allows (0.42 m + 0.1 m)
  door_runs: true      # a refused edge through a door is replaced by a straight run along its axis
  recovery_flip: true  # a wedge recovery that got nowhere drives the other way next
  retry_when_unreachable: true  # abandoned goals are retried once no open frontier is reachable
rrt:
  edge_check: view     # not DSVP's 0.5 m box over known free voxels: at 0.3 m voxels a door
                       # frame anywhere in a voxel leaves an 0.8-0.9 m door one or two free columns
