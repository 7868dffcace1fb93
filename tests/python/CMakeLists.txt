# One ctest per tests/python/test_*.py, run by Debian's pytest with the
# build tree's module first on PYTHONPATH.
execute_process(COMMAND ${FLCTUNE_PYTHON_EXECUTABLE} -c "import pytest" RESULT_VARIABLE pytest_missing OUTPUT_QUIET ERROR_QUIET)
if(pytest_missing)
  message(STATUS "flctune: python tests off (${FLCTUNE_PYTHON_EXECUTABLE} cannot import pytest: python3-pytest)")
  return()
endif()
file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test ${python_tests})
  get_filename_component(name ${test} NAME_WE)
  add_test(NAME python.${name}
           COMMAND ${FLCTUNE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test})
  set_tests_properties(python.${name} PROPERTIES LABELS python
    ENVIRONMENT "PYTHONPATH=${FLCTUNE_PYTHON_DIR};FLCTUNE_CLI=$<TARGET_FILE:flctune>;FLCTUNE_SOURCE_DIR=${CMAKE_SOURCE_DIR};FLCTUNE_FUZZYLITE_EXAMPLES=/usr/share/doc/fuzzylite/examples")
endforeach()
