# DSVP forest defaults (HongbiaoZ/dsv_planner dsvp_launch/config).
map:
  resolution: 0.35
rrt:
  steer_max: 1.3
  steer_min: 1.3
dsvp:
  cutoff_new_nodes: 200
  loop_count_factor: 1000
gain:
  min_effective_gain: 5
