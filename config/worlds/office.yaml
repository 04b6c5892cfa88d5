# DSVP indoor defaults (HongbiaoZ/dsv_planner dsvp_launch/config/exploration_indoor.yaml), as for the corridor.
map:
  resolution: 0.30
rrt:
  steer_max: 0.8
  steer_min: 0.6
  loop_count_factor: 1500
dsvp:
  cutoff_new_nodes: 200
  min_vertex_dist: 0.6
  frontier_resolution: 0.5
  frontier_filter: 1.0
  frontier_search_box: 42.0
gain:
  min_effective_gain: 10
