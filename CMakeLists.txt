cmake_minimum_required(VERSION 3.25)
project(flctune VERSION 0.1.0 DESCRIPTION "Tune fuzzy logic controllers for mobile-robot navigation" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(FLCTUNE_TESTS "Build the GoogleTest suite" ON)
option(FLCTUNE_BENCH "Build experiments/benchmarks (links fuzzylite and pagmo2 as references)" OFF)
set(FLCTUNE_WITH_MPI "AUTO" CACHE STRING "Island model over MPI: ON, OFF or AUTO (on when Open MPI is found)")
set(FLCTUNE_WITH_ROS "AUTO" CACHE STRING "ROS 1 nodes (ros/): ON, OFF or AUTO (on when roscpp and the messages are found)")

# Every third-party library is a Debian package (scripts/install-deps).
find_package(box2d 2.4 REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)

set(FLCTUNE_HAVE_MPI 0)
if(NOT FLCTUNE_WITH_MPI STREQUAL "OFF")
  if(FLCTUNE_WITH_MPI STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS CXX)
  else()
    find_package(MPI QUIET COMPONENTS CXX)
  endif()
  if(MPI_CXX_FOUND)
    set(FLCTUNE_HAVE_MPI 1)
  endif()
endif()
message(STATUS "flctune: MPI islands ${FLCTUNE_HAVE_MPI}, benchmarks ${FLCTUNE_BENCH}, tests ${FLCTUNE_TESTS}")

configure_file(cmake/config.hpp.in ${CMAKE_BINARY_DIR}/generated/flctune/config.hpp @ONLY)

# Warnings for our own targets only.
add_library(flctune_warnings INTERFACE)
target_compile_options(flctune_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

include(cmake/flctune_module.cmake)

add_subdirectory(base)
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(optimizers)
add_subdirectory(apps)
add_subdirectory(ros)
include(cmake/flctune_install.cmake)  # cmake --install: libraries, headers, CLI, flctuneConfig.cmake, flctune.pc

if(FLCTUNE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLCTUNE_BENCH)
  add_subdirectory(experiments/benchmarks)
endif()
