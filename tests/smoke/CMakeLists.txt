# Whole-loop smoke runs: the built `explore` binary on each world with each
# detector for 120 s of sim time, checked through summary.json (smoke_run.cmake),
# plus the CLI's error handling (smoke_cli.cmake).
#
# Explored-volume floors: about 70% of what the runs reached when they were set
# (seed 1, 120 s; measured values in the comments, with the safety layer and
# its obstacle grid; seeds 2 and 3 reach 0.7-1.2 of these), so that a regression in
# sensing, mapping, detection or planning fails the test. The runs are
# deterministic: a run that collides fails every time until the vehicle,
# terrain check or follower is fixed.
set(SMOKE_DURATION 120)
# Measured with the faithful detectors (Alg. 3's stop rule, DSVP's box edge check,
# frontier-voxel bias, pruned graph and goal-to-goal cadence), the body-shaped
# edge checks, planner.frontier_check_range, the safety layer reading the view's
# cells at their centres (safety.view_cell_extent 0), tall neighbours as obstacles
# (terrain.tall_neighbour_is_step false) and wedged edges restorable, seed 1, 120 s;
# floors at 70%.
set(SMOKE_MIN_corridor_ada 1685)  # measured: 2408 m^3
set(SMOKE_MIN_corridor_dsvp 1760)  # measured: 2515 m^3
set(SMOKE_MIN_forest_ada 8142)  # measured: 11632 m^3
set(SMOKE_MIN_forest_dsvp 6521)  # measured: 9317 m^3
set(SMOKE_MIN_garage_ada 4654)  # measured: 6649 m^3
set(SMOKE_MIN_garage_dsvp 4351)  # measured: 6217 m^3
# The worlds of issue 13 (0.8-0.9 m doors, 19-20 deg slopes, 5 cm curbs). In the office
# both end 'complete' within 120 s without entering a room (README, known limits);
# 'stuck' is accepted there too.
set(SMOKE_MIN_office_ada 434)  # measured: 621 m^3
set(SMOKE_MIN_office_dsvp 424)  # measured: 606 m^3
set(SMOKE_ALLOW_STUCK_office ON)
set(SMOKE_MIN_decks_ada 2010)  # measured: 2872 m^3
set(SMOKE_MIN_decks_dsvp 2037)  # measured: 2910 m^3
set(SMOKE_MIN_hillside_ada 1089)  # measured: 1556 m^3
set(SMOKE_MIN_hillside_dsvp 1173)  # measured: 1676 m^3
# The two ablations in one world.
set(SMOKE_MIN_corridor_ada-window 1785)  # measured: 2551 m^3
set(SMOKE_MIN_corridor_ada-sampling 2635)  # measured: 3765 m^3

function(smoke_run world detector)
  set(name smoke.${world}.${detector})
  set(allow_stuck OFF)
  if(SMOKE_ALLOW_STUCK_${world})
    set(allow_stuck ON)
  endif()
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND}
      -DEXPLORE=$<TARGET_FILE:explore_cli>
      -DWORLD=${world} -DDETECTOR=${detector} -DSEED=1 -DDURATION=${SMOKE_DURATION}
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs/${world}_${detector}
      -DMIN_VOLUME=${SMOKE_MIN_${world}_${detector}}
      -DALLOW_STUCK=${allow_stuck}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke_run.cmake)
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 LABELS smoke)
endfunction()

foreach(world corridor forest garage office decks hillside)
  foreach(detector ada dsvp)
    smoke_run(${world} ${detector})
  endforeach()
endforeach()
smoke_run(corridor ada-window)
smoke_run(corridor ada-sampling)

# A smoke run with an option file, config/options/<option>.yaml; further arguments go to
# smoke_run.cmake (-DALLOW_STUCK=ON, -DREACH_LEVEL=N).
function(smoke_option_run option world detector seed duration min_volume)
  set(name smoke.${world}-${option}.${detector})
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND}
      -DEXPLORE=$<TARGET_FILE:explore_cli>
      -DWORLD=${world} -DDETECTOR=${detector} -DSEED=${seed} -DDURATION=${duration}
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs/${world}-${option}_${detector}
      -DMIN_VOLUME=${min_volume} ${ARGN}
      -DCONFIG=${PROJECT_SOURCE_DIR}/config/options/${option}.yaml
      -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke_run.cmake)
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 LABELS smoke)
endfunction()

# The office with config/options/narrow-doors.yaml, seed 5. The floor lies between what
# 120 s reach without entering a room (583-630 m^3 at the defaults, seeds 1-5, either
# detector) and what these runs reach (rooms entered): it fails when none is.
# Measured: ada 730.1, dsvp 835.8 m^3 (3 and 4 rooms), with the file's door runs, fine
# steps, stop turning and the planner's recovery_flip and retry_when_unreachable (before
# those two: ada 736.4; before the three: 794.6 and 771.5 m^3, 3 rooms each).
foreach(detector ada dsvp)
  smoke_option_run(narrow-doors office ${detector} 5 ${SMOKE_DURATION} 700 -DALLOW_STUCK=ON)
endforeach()

# The decks with config/options/multi-level.yaml, 300 s: the vehicle must reach deck 1
# (Ada seed 2 at 202.8 s, DSVP seed 3 at 244.2 s when measured, with the file's
# follow_unseen without its car rule, and z_minus; DSVP at 244.6 s with the wheels' edge
# normals). The floor lies between what 300 s explore without leaving deck 0 (2967.5 /
# 2988.9 m^3 at the defaults, seed 1; 2959.0 with an earlier file, DSVP seed 2) and these
# runs (4421.0 / 4432.3 m^3; DSVP 4353.4 with the edge normals).
smoke_option_run(multi-level decks ada 2 300 3500 -DREACH_LEVEL=1)
smoke_option_run(multi-level decks dsvp 3 300 3500 -DREACH_LEVEL=1)
# The garage with the file, Ada seed 5, 650 s: the vehicle must reach deck 1 (at 588.8 s
# when measured; no run of seeds 1-6 reaches it sooner with the file). The floor lies
# between what 650 s explore on deck 0 (15872.6-18121.3 m^3, the other 10 runs of seeds
# 1-6 at 650 s; Ada seed 6 ended `stuck` at 257 s) and this run (22507.3 m^3).
smoke_option_run(multi-level garage ada 5 650 20000 -DREACH_LEVEL=1)

# The office with config/options/buildings.yaml (both files and the settings their union
# needed), DSVP seed 1, 120 s: 783.8 m^3, 4 rooms, 0 collisions when measured (the same
# with planner.climb_first); with
# obstacle_grid.raised 0 a corner hits a chair at 34.5 s (2 collisions). The floor is the
# narrow-doors run's: above what 120 s reach without entering a room (583-630 m^3).
smoke_option_run(buildings office dsvp 1 ${SMOKE_DURATION} 700)
# The decks with the file, DSVP seed 1, 200 s: 3127.1 m^3, `timeout` (2985.8 before
# planner.climb_first); with safety.gentle_turns false the robot stands beside the
# walkway's parapet and the run ends `stuck` at 165 s (2816.1 m^3), which fails it. The
# floor: the defaults' 200 s (2979.4 m^3) less a margin.
smoke_option_run(buildings decks dsvp 1 200 2900)
# The garage with the file, DSVP seed 1, 120 s: the vehicle must reach deck 1 (at 29.4 s,
# 8311.3 m^3 when measured); with planner.climb_first 0 it stays on deck 0 (7222.1 m^3),
# which fails it. The floor: 70% of the run, as the worlds' smoke runs.
smoke_option_run(buildings garage dsvp 1 ${SMOKE_DURATION} 5800 -DREACH_LEVEL=1)

add_test(NAME smoke.cli
  COMMAND ${CMAKE_COMMAND}
    -DEXPLORE=$<TARGET_FILE:explore_cli>
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli
    -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke_cli.cmake)
set_tests_properties(smoke.cli PROPERTIES TIMEOUT 300 LABELS smoke)
