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
set(SMOKE_MIN_corridor_ada 1454)  # measured: 2078 m^3
set(SMOKE_MIN_corridor_dsvp 2266)  # measured: 3238 m^3
set(SMOKE_MIN_forest_ada 7344)  # measured: 10492 m^3
set(SMOKE_MIN_forest_dsvp 7386)  # measured: 10552 m^3
set(SMOKE_MIN_garage_ada 5508)  # measured: 7869 m^3
set(SMOKE_MIN_garage_dsvp 6908)  # measured: 9870 m^3
# The worlds of issue 13 (0.8-0.9 m doors, 19-20 deg slopes, 5 cm curbs), measured with
# their first version (seed 1, 120 s; the office runs end 'complete' at about 26 m of
# travel: with terrain.body_margin 0.15 no edge passes its doors, so no frontier lies
# in a room):
set(SMOKE_MIN_office_ada 422)  # measured: 603 m^3
set(SMOKE_MIN_office_dsvp 413)  # measured: 590 m^3
set(SMOKE_MIN_decks_ada 1731)  # measured: 2474 m^3
set(SMOKE_MIN_decks_dsvp 2061)  # measured: 2945 m^3
set(SMOKE_MIN_hillside_ada 1180)  # measured: 1686 m^3
set(SMOKE_MIN_hillside_dsvp 1108)  # measured: 1584 m^3

foreach(world corridor forest garage office decks hillside)
  foreach(detector ada dsvp)
    set(name smoke.${world}.${detector})
    add_test(NAME ${name}
      COMMAND ${CMAKE_COMMAND}
        -DEXPLORE=$<TARGET_FILE:explore_cli>
        -DWORLD=${world} -DDETECTOR=${detector} -DSEED=1 -DDURATION=${SMOKE_DURATION}
        -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs/${world}_${detector}
        -DMIN_VOLUME=${SMOKE_MIN_${world}_${detector}}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke_run.cmake)
    set_tests_properties(${name} PROPERTIES TIMEOUT 600 LABELS smoke)
  endforeach()
endforeach()

add_test(NAME smoke.cli
  COMMAND ${CMAKE_COMMAND}
    -DEXPLORE=$<TARGET_FILE:explore_cli>
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli
    -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke_cli.cmake)
set_tests_properties(smoke.cli PROPERTIES TIMEOUT 300 LABELS smoke)
