# Fuzz targets (config loader, world loader, --set parser). Every build replays the
# committed seed corpus and the reproducers of issue 17 through the same entry points
# (replay_main.cpp); with -DEXPLORE_FUZZ=ON and clang, libFuzzer binaries are built
# too (README, "Build options").
foreach(target config world set)
  add_executable(fuzz_${target}_replay fuzz_${target}.cpp replay_main.cpp)
  target_link_libraries(fuzz_${target}_replay PRIVATE explore::sim explore_options)
  target_compile_definitions(fuzz_${target}_replay PRIVATE
    EXPLORE_FUZZ_WORLD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus/world")
  add_test(NAME fuzz.replay.${target}
    COMMAND fuzz_${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target} ${CMAKE_CURRENT_SOURCE_DIR}/repro/${target})
  set_tests_properties(fuzz.replay.${target} PROPERTIES TIMEOUT 300 LABELS fuzz)
  if(EXPLORE_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE explore::sim explore_options)
    target_compile_definitions(fuzz_${target} PRIVATE
      EXPLORE_FUZZ_WORLD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus/world")
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
