# DSVP garage defaults (HongbiaoZ/dsv_planner dsvp_launch/config).
map:
  resolution: 0.35
rrt:
  steer_max: 1.5
  steer_min: 1.2
dsvp:
  cutoff_new_nodes: 150
  loop_count_factor: 1000
gain:
  min_effective_gain: 10
