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
terrain:
  footprint_radius: 0.65
