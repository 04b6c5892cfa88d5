# Base configuration of every run. The defaults themselves live in the Params
# structs of each module (with a comment naming their source); this file holds
# only what differs from them for all worlds. Layering of a run:
#   config/base.yaml -> config/worlds/<world>.yaml -> config/detectors/<detector>.yaml
#   -> --config FILE ... -> --set section.key=value ...
# The effective result is written to <out>/config.yaml.
episode:
  planning_period_s: 0.5
# A 0.6 x 0.6 m body turning in place sweeps a circle of radius 0.42 m (its half
# diagonal), and the follower strays from the checked edges by a few cm. With
# 0.35 m its corners touched walls when it turned next to them (4 collisions in
# 25 s in the episode test room); with 0.45 m (a plus-shaped footprint at 0.35 m
# cells) it touched a tree in the forest (120 s smoke run, DSVP); with 0.55 m
# (3 x 3 cells) it still touched the test room's wall turning at a goal 0.43 m
# from it. 0.65 m: 3 x 3 cells plus one more on each axis at 0.30 m, 3 x 3 at
# 0.35 m; zero collisions in every smoke run and the room test.
# It is the turning circle: checked at nodes and where a path turns in place; edges
# are checked with the body itself oriented along them (terrain.body_*).
# body_margin: 0.15 m a side, not the 0.075 m default (which fits the body through an
# 0.8 m gap): the safety layer keeps 0.1 m (safety.clearance) and the follower strays
# a few cm, so edges planned closer were fought by it. Corridor, ada, seed 1, 600 s:
# 0.075 m -> 5133 m^3, 28982 vetoes, 41 goals abandoned; 0.15 m -> 7119 m^3, 9427
# vetoes, 12 abandoned (the 0.65 m disc before: 6256 m^3, 1290 vetoes, 1 abandoned).
terrain:
  footprint_radius: 0.65
  body_margin: 0.15
