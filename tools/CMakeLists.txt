# The explore CLI (tools/explore is the bootstrap wrapper around it).
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)

# The version (tools/version.cmake) is looked up again when the checkout changes:
# a commit or checkout (HEAD's reflog, the index) or an edit of a tracked file, so
# that a new commit needs no reconfigure and an unchanged tree has nothing to do.
# The generated source changes, and explore relinks, only when the version does.
set(EXPLORE_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/explore_version.cpp)
set(EXPLORE_VERSION_STAMP ${CMAKE_CURRENT_BINARY_DIR}/explore_version.stamp)
set(version_deps ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake)
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --absolute-git-dir
                RESULT_VARIABLE git_rc OUTPUT_VARIABLE git_dir ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
if(git_rc EQUAL 0)
  foreach(f HEAD index logs/HEAD)
    if(EXISTS ${git_dir}/${f})
      list(APPEND version_deps ${git_dir}/${f})
    endif()
  endforeach()
  execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} ls-files
                  OUTPUT_VARIABLE tracked ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  string(REPLACE "\n" ";" tracked "${tracked}")
  foreach(f ${tracked})
    if(EXISTS ${PROJECT_SOURCE_DIR}/${f})
      list(APPEND version_deps ${PROJECT_SOURCE_DIR}/${f})
    endif()
  endforeach()
endif()
add_custom_command(OUTPUT ${EXPLORE_VERSION_STAMP}
  BYPRODUCTS ${EXPLORE_VERSION_CPP}
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${EXPLORE_VERSION_CPP}
          -DSTAMP=${EXPLORE_VERSION_STAMP} -DPROJECT_VERSION=${PROJECT_VERSION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  DEPENDS ${version_deps}
  COMMENT "explore version" VERBATIM)
add_custom_target(explore_version DEPENDS ${EXPLORE_VERSION_STAMP})
add_executable(explore_cli ${CLI_SOURCES} ${EXPLORE_VERSION_CPP})
add_dependencies(explore_cli explore_version)
set_target_properties(explore_cli PROPERTIES OUTPUT_NAME explore)
target_link_libraries(explore_cli PRIVATE explore::sim CLI11::CLI11)
