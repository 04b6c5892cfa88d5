# The explore CLI (tools/explore is the bootstrap wrapper around it).
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
# The version is looked up at every build (a new commit needs no reconfigure);
# the generated file changes, and explore relinks, only when the version does.
set(EXPLORE_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/explore_version.cpp)
add_custom_target(explore_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${EXPLORE_VERSION_CPP}
          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${EXPLORE_VERSION_CPP}
  COMMENT "" VERBATIM)
add_executable(explore_cli ${CLI_SOURCES} ${EXPLORE_VERSION_CPP})
add_dependencies(explore_cli explore_version)
set_target_properties(explore_cli PROPERTIES OUTPUT_NAME explore)
target_link_libraries(explore_cli PRIVATE explore::sim CLI11::CLI11)
