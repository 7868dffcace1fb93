# One GoogleTest executable per tests/<module>/<name>_test.cpp, so a test file
# pins one source file (tests mirror the modules) and a broken file never hides the others.
find_package(GTest REQUIRED)
include(GoogleTest)

# The LD_PRELOAD shim of the disk-full tests (apps/run_directory_test.cpp).
add_library(flctune_enospc_shim SHARED apps/enospc_shim.cpp)
target_link_libraries(flctune_enospc_shim PRIVATE ${CMAKE_DL_LIBS})

# Paths the tests need; absolute paths exist only in the build tree, never in git.
set(FLCTUNE_TEST_DEFS
  FLCTUNE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FLCTUNE_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  FLCTUNE_SHARED_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data"
  FLCTUNE_CLI="$<TARGET_FILE:flctune>"
  FLCTUNE_ENOSPC_SHIM="$<TARGET_FILE:flctune_enospc_shim>"
  FLCTUNE_FUZZYLITE_EXAMPLES="/usr/share/doc/fuzzylite/examples")

function(flctune_tests module)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  foreach(source ${test_sources})
    get_filename_component(name ${source} NAME_WE)
    set(target test_${module}_${name})
    add_executable(${target} ${source})
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main flctune_warnings)
    target_compile_definitions(${target} PRIVATE ${FLCTUNE_TEST_DEFS})
    add_dependencies(${target} flctune flctune_enospc_shim)
    gtest_discover_tests(${target} TEST_PREFIX "${module}." DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS ${module})
  endforeach()
endfunction()

flctune_tests(base flctune::base)
flctune_tests(core flctune::core)
flctune_tests(optimizers flctune::optimizers)
flctune_tests(sim flctune::sim flctune::core)
flctune_tests(apps flctune::apps)
flctune_tests(ros flctune::ros_core flctune::apps)
add_subdirectory(install)  # the consumer project against a staging install
add_subdirectory(${PROJECT_SOURCE_DIR}/ros/test ros)  # the rostest closed loop (skipped without ROS)
add_subdirectory(fuzz)

# pytest (tests/python; Debian's python3-pytest) on the module of the build tree.
if(FLCTUNE_PYTHON_DIR)
  add_subdirectory(python)
endif()
