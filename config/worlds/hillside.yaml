# DSVP forest defaults (HongbiaoZ/dsv_planner dsvp_launch/config/exploration_forest.yaml), as for the forest.
map:
  resolution: 0.35
rrt:
  steer_max: 1.3
  steer_min: 1.3
  loop_count_factor: 1000
dsvp:
  cutoff_new_nodes: 200
  min_vertex_dist: 1.0
  frontier_resolution: 0.8
  frontier_filter: 2.5
  frontier_search_box: 40.0
gain:
  min_effective_gain: 5
