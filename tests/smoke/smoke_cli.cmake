# The CLI's contract for `explore run`: help, rejected options, one-line errors,
# refused non-empty --out. Inputs: EXPLORE, WORK (a scratch directory).
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(expect_run expected_rc pattern)
  execute_process(COMMAND ${EXPLORE} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL expected_rc)
    message(FATAL_ERROR "explore ${ARGN}: exit ${rc}, expected ${expected_rc}\n${out}\n${err}")
  endif()
  if(NOT "${out}${err}" MATCHES "${pattern}")
    message(FATAL_ERROR "explore ${ARGN}: output does not match '${pattern}':\n${out}\n${err}")
  endif()
endfunction()

expect_run(0 "--detector" run --help)
expect_run(0 "--snapshot-every" run --help)
expect_run(1 "^explore: error: [^\n]*unknown-flag[^\n]*\n$" run --world corridor --detector ada --out ${WORK}/x --unknown-flag)
expect_run(1 "^explore: error: [^\n]*detector[^\n]*\n$" run --world corridor --detector rrt --out ${WORK}/x)
expect_run(1 "^explore: error: [^\n]*--world is required[^\n]*\n$" run --detector ada --out ${WORK}/x)
expect_run(1 "^explore: error: [^\n]*no_such_world[^\n]*\n$" run --world no_such_world --detector ada --out ${WORK}/x)
expect_run(1 "^explore: error: [^\n]*nope[^\n]*\n$" run --world corridor --detector ada --out ${WORK}/x --set map.nope=1)
expect_run(1 "^explore: error: [^\n]*resolution[^\n]*\n$" run --world corridor --detector ada --out ${WORK}/x --set map.resolution=-1)

# A non-empty --out is refused without --force, and nothing in it is touched.
file(WRITE ${WORK}/full/keep.txt "user data")
expect_run(1 "^explore: error: [^\n]*not empty[^\n]*\n$" run --world corridor --detector ada --duration 1 --out ${WORK}/full)
if(EXISTS ${WORK}/full/summary.json)
  message(FATAL_ERROR "a refused run wrote into --out")
endif()
# With --force it runs (a short run: 2 s of sim time) and leaves every file.
expect_run(0 "" run --world corridor --detector ada --duration 2 --out ${WORK}/full --force --snapshot-every 0 --quiet)
foreach(f metrics.csv trajectory.csv windows.csv summary.json config.yaml map.bt keep.txt)
  if(NOT EXISTS ${WORK}/full/${f})
    message(FATAL_ERROR "missing ${WORK}/full/${f} after a forced run")
  endif()
endforeach()
file(READ ${WORK}/full/config.yaml cfg)
if(NOT cfg MATCHES "duration_s: 2")
  message(FATAL_ERROR "config.yaml does not hold the --duration given:\n${cfg}")
endif()

# Issue 14's CLI: --version, the list of worlds, suggestions for misspellings, the
# valid range of --duration, exit codes and the default duration in --help, and
# usage lines naming `explore` (not the binary's path).
expect_run(0 "^explore [0-9]+\\.[0-9]+\\.[0-9]+" --version)
expect_run(0 "corridor  Indoor office floor[^\n]*\ndecks  [^\n]*\nforest  [^\n]*\ngarage  [^\n]*\nhillside  [^\n]*\noffice  [^\n]*\n$" worlds)
expect_run(1 "^explore: error: unknown command 'rnu' \\(did you mean 'run'\\?\\); the commands are worlds, world-info, run, bench, timelapse, report[^\n]*\n$" rnu --world corridor)
expect_run(1 "^explore: error: unknown option '--seeed' \\(did you mean '--seed'\\?\\)[^\n]*\n$" run --world corridor --detector ada --out ${WORK}/x --seeed 3)
expect_run(1 "^explore: error: unknown world 'corridr' \\(did you mean 'corridor'\\?\\); the shipped worlds are corridor, decks, forest, garage, hillside, office[^\n]*\n$" run --world corridr --detector ada --out ${WORK}/x)
expect_run(1 "^explore: error: unknown world 'forrest' \\(did you mean 'forest'\\?\\)" world-info forrest)
expect_run(1 "^explore: error: --duration: expected a number of seconds in \\(0, 1e\\+06\\][^\n]*got '-5'\n$" run --world corridor --detector ada --out ${WORK}/x --duration -5)
expect_run(1 "^explore: error: bench: --duration: expected a number of seconds in \\(0, 1e\\+06\\][^\n]*\n$" bench --worlds corridor --out ${WORK}/b --duration -5)
expect_run(1 "^explore: error: --seed: expected an integer in \\[0, 18446744073709551615\\], got '-1'\n$" run --world corridor --detector ada --out ${WORK}/x --seed -1)
expect_run(0 "Usage: explore \\[OPTIONS\\] SUBCOMMAND.*Exit codes: 0 ok[^\n]*1 bad input[^\n]*130 interrupted[^\n]*143 terminated" --help)
expect_run(0 "Usage: explore run \\[OPTIONS\\].*1800 s" run --help)
if(EXISTS ${WORK}/x/summary.json OR EXISTS ${WORK}/b/runs)
  message(FATAL_ERROR "a refused command wrote into its --out")
endif()
# world-info shows the geometry of a world whose start is invalid, and names the item
# the start touches.
file(WRITE ${WORK}/bad_start.yaml "name: bad_start\nbounds: {min: [-10, -10, -1], max: [10, 10, 4]}\nstart: {x: 0, y: 0}\nitems:\n  - {type: box, position: [0, 0, -0.2], size: [20, 20, 0.2]}\n  - {type: box, tag: crate, position: [0.4, 0, 0], size: [0.4, 0.4, 0.5]}\n")
expect_run(1 "start: +INVALID[^\n]*touches triangle [0-9]+ of item 1 \\(box, tag 'crate'\\).*item bounds:\n  item 0 \\(box, [0-9]+ triangles\\): \\[-10.00, -10.00, -0.20\\] \\.\\. \\[10.00, 10.00, 0.00\\]\n  item 1 \\(box, tag crate, 12 triangles\\): \\[0.20, -0.20, 0.00\\] \\.\\. \\[0.60, 0.20, 0.50\\]\n" world-info ${WORK}/bad_start.yaml)
