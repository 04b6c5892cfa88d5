cmake_minimum_required(VERSION 3.22)
project(explore LANGUAGES C CXX VERSION 0.1.0)

# Release by default: the simulator is only useful fast.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(EXPLORE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(EXPLORE_BUILD_TESTS "Build GoogleTest unit tests and CTest smoke runs" ON)
option(EXPLORE_BUILD_BENCH "Build Google Benchmark targets" ON)
option(EXPLORE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; implies EXPLORE_SANITIZE)" OFF)
if(EXPLORE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "EXPLORE_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  set(EXPLORE_SANITIZE ON)
endif()

# Warnings and sanitizers go on an interface target that every module links,
# never into global flags.
add_library(explore_options INTERFACE)
target_compile_options(explore_options INTERFACE -Wall -Wextra)
if(EXPLORE_SANITIZE)
  # float-cast-overflow is not part of gcc's `undefined` (it is of clang's): issue 17's
  # tessellation and ground-truth defects were float-to-integer overflows.
  target_compile_options(explore_options INTERFACE -fsanitize=address,undefined,float-cast-overflow
    -fno-omit-frame-pointer)
  target_link_options(explore_options INTERFACE -fsanitize=address,undefined,float-cast-overflow)
endif()
if(EXPLORE_FUZZ)
  # Coverage instrumentation for every module; the fuzz targets link libFuzzer's main.
  target_compile_options(explore_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
target_include_directories(explore_options INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(octomap REQUIRED)
find_package(embree 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nanoflann REQUIRED)
find_package(CLI11 REQUIRED)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)

# octomap's config exports plain variables; wrap them in a target.
add_library(explore_octomap INTERFACE)
target_include_directories(explore_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(explore_octomap INTERFACE ${OCTOMAP_LIBRARIES})

add_subdirectory(detector)
add_subdirectory(planner)
add_subdirectory(sim)
add_subdirectory(tools)

if(EXPLORE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(EXPLORE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/bench)
endif()
