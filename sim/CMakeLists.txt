# explore::sim - world, Embree LiDAR, Bullet vehicle, metrics, renderer, config, episode.
# Embree, Bullet, Assimp and OSMesa stay private: no other module sees them.
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(explore_sim STATIC ${SIM_SOURCES})
add_library(explore::sim ALIAS explore_sim)
target_link_libraries(explore_sim
  PUBLIC explore::detector explore::planner
  PRIVATE embree PkgConfig::BULLET PkgConfig::OSMESA assimp::assimp yaml-cpp nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads)
target_include_directories(explore_sim SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_compile_definitions(explore_sim PRIVATE EXPLORE_DEFAULT_ROOT="${PROJECT_SOURCE_DIR}")
# The prism field's per-ray and per-prism loops vectorise only without errno from sqrt and
# without trapping float compares; neither is used, and results stay IEEE (no reassociation).
set_source_files_properties(prism_field.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
