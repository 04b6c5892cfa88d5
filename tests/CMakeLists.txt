# One GoogleTest executable per test file, mirrored on the source tree:
# tests/<module>/test_<file>.cpp tests <module>/<file>.cpp.
include(GoogleTest)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/sim/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/detector/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/planner/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_*.cpp)
foreach(src ${TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(module ${dir} NAME)
  set(target ${module}_${name})
  add_executable(${target} ${src})
  # Some tests run the CLI binary itself.
  add_dependencies(${target} explore_cli)
  target_link_libraries(${target} PRIVATE explore::sim GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
    EXPLORE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EXPLORE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # Sim-internal tests may include Embree/Bullet directly.
  if(module STREQUAL "sim")
    target_link_libraries(${target} PRIVATE embree PkgConfig::BULLET)
  endif()
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST TEST_PREFIX "${module}." PROPERTIES TIMEOUT 300)
endforeach()

# Whole-loop smoke runs (CTest scripts calling the explore binary).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/smoke/CMakeLists.txt)
  add_subdirectory(smoke)
endif()

# explore bench through a real single-node Slurm (needs root, label slurm).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/slurm/CMakeLists.txt)
  add_subdirectory(slurm)
endif()

# Fuzz targets and the replay of their seed corpus and reproducers.
add_subdirectory(fuzz)

# explore report's page in headless Chromium (label browser).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/report/CMakeLists.txt)
  add_subdirectory(report)
endif()
