# explore::detector - the robot's map (OctoMap + 2.5D view), RRT core, gain, detectors.
file(GLOB DETECTOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT DETECTOR_SOURCES)  # while a module is still empty
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp "")
  set(DETECTOR_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/empty.cpp)
endif()
add_library(explore_detector STATIC ${DETECTOR_SOURCES})
add_library(explore::detector ALIAS explore_detector)
target_link_libraries(explore_detector PUBLIC explore_options Eigen3::Eigen explore_octomap nanoflann::nanoflann Threads::Threads)
