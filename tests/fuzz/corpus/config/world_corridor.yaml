# DSVP indoor defaults (HongbiaoZ/dsv_planner dsvp_launch/config).
map:
  resolution: 0.30
rrt:
  steer_max: 0.8
  steer_min: 0.6
dsvp:
  cutoff_new_nodes: 200
  loop_count_factor: 1500
gain:
  min_effective_gain: 10
