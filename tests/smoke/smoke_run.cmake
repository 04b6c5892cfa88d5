# One smoke run: explore run ... then assertions on summary.json and the run files.
# Inputs: EXPLORE, WORLD, DETECTOR, SEED, DURATION, OUT, MIN_VOLUME; optional CONFIG (a
# --config layer).
foreach(v EXPLORE WORLD DETECTOR SEED DURATION OUT MIN_VOLUME)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "smoke_run.cmake: ${v} is not set")
  endif()
endforeach()

set(config_args "")
if(CONFIG)
  set(config_args --config ${CONFIG})
endif()
execute_process(
  COMMAND ${EXPLORE} run --world ${WORLD} --detector ${DETECTOR} --seed ${SEED} --duration ${DURATION}
          --out ${OUT} --force --snapshot-every 0 ${config_args}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "explore run exited with ${rc}:\n${out}\n${err}")
endif()

foreach(f metrics.csv trajectory.csv windows.csv summary.json config.yaml map.bt)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "missing run file ${OUT}/${f}")
  endif()
endforeach()

file(READ ${OUT}/summary.json json)
string(JSON status GET "${json}" status)
string(JSON reason GET "${json}" reason)
string(JSON collisions GET "${json}" collisions)
string(JSON volume GET "${json}" explored_volume_m3)
string(JSON windows GET "${json}" windows)
string(JSON rtf GET "${json}" real_time_factor)
string(JSON traveled GET "${json}" traveled_m)
message(STATUS "${WORLD}/${DETECTOR}: status ${status}, explored ${volume} m3 (floor ${MIN_VOLUME}), "
               "traveled ${traveled} m, ${windows} windows, ${collisions} collisions, RTF ${rtf}")

set(failures "")
if(NOT (status STREQUAL "timeout" OR status STREQUAL "complete" OR (ALLOW_STUCK AND status STREQUAL "stuck")))
  # stuck fails a smoke run, except in a world whose known limit it is (ALLOW_STUCK)
  string(APPEND failures "status is '${status}' (${reason}); ")
endif()
if(NOT collisions EQUAL 0)
  string(APPEND failures "${collisions} collisions; ")
endif()
if(volume LESS MIN_VOLUME)
  string(APPEND failures "explored volume ${volume} m3 below the floor ${MIN_VOLUME} m3; ")
endif()
if(windows LESS 1)
  string(APPEND failures "no detector window ran; ")
endif()
if(failures)
  message(FATAL_ERROR "${WORLD}/${DETECTOR}: ${failures}")
endif()
