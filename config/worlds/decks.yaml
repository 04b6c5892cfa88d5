# DSVP garage defaults (HongbiaoZ/dsv_planner dsvp_launch/config/exploration_garage.yaml), as for the garage.
map:
  resolution: 0.35
rrt:
  steer_max: 1.5
  steer_min: 1.2
  loop_count_factor: 1000
dsvp:
  cutoff_new_nodes: 150
  min_vertex_dist: 0.8
  frontier_resolution: 0.6
  frontier_filter: 1.3
  frontier_search_box: 40.0
gain:
  min_effective_gain: 10
