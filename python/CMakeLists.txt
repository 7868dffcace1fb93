# The `flctune` Python module (pybind11, numpy; Debian's pybind11-dev and
# python3-numpy). Built into build/python/ (PYTHONPATH=build/python imports
# it), installed by `cmake --install` into the interpreter's platlib dir
# under the install prefix. Off when pybind11 is missing
# (FLCTUNE_PYTHON=AUTO) or on request (OFF).
set(FLCTUNE_PYTHON "AUTO" CACHE STRING "Python module: ON, OFF or AUTO (on when pybind11 and numpy are found)")
if(FLCTUNE_PYTHON STREQUAL "OFF")
  return()
endif()
# A sanitized module cannot be loaded by an uninstrumented python3 (the
# ASan runtime must come first): the sanitizer presets build without it.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  message(STATUS "flctune: Python module off (sanitizer build)")
  return()
endif()

# Debian's interpreter (where python3-numpy and python3-pytest live), ahead
# of any python3 earlier on PATH (pyenv, conda) that lacks them.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
if(FLCTUNE_PYTHON STREQUAL "ON")
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)
else()
  find_package(Python 3.9 QUIET COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(NOT pybind11_FOUND OR NOT Python_FOUND)
    message(STATUS "flctune: Python module off (pybind11 or the Python headers not found)")
    return()
  endif()
endif()
execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy" RESULT_VARIABLE numpy_missing OUTPUT_QUIET ERROR_QUIET)
if(numpy_missing)
  if(FLCTUNE_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "flctune: ${Python_EXECUTABLE} cannot import numpy (python3-numpy)")
  endif()
  message(STATUS "flctune: Python module off (${Python_EXECUTABLE} cannot import numpy)")
  return()
endif()
message(STATUS "flctune: Python module on (${Python_EXECUTABLE})")

file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(flctune_python MODULE NO_EXTRAS ${python_sources})  # NO_EXTRAS: no LTO (a slow link)
set_target_properties(flctune_python PROPERTIES OUTPUT_NAME flctune
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(flctune_python PRIVATE flctune::apps flctune_warnings)
set(FLCTUNE_PYTHON_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
set(FLCTUNE_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)

# cmake --install: <prefix>/lib/python3.X/dist-packages on Debian (what
# python3 searches for the prefix /usr/local), site-packages elsewhere; or
# FLCTUNE_PYTHON_INSTALL_DIR (relative to the prefix).
execute_process(COMMAND ${Python_EXECUTABLE} -c
                "import os, sys, sysconfig; print('lib/python%d.%d/%s' % (sys.version_info[0], sys.version_info[1], os.path.basename(sysconfig.get_path('platlib'))))"
                OUTPUT_VARIABLE platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
set(FLCTUNE_PYTHON_INSTALL_DIR "${platlib}" CACHE STRING "Where cmake --install puts the Python module (relative to the prefix)")
install(TARGETS flctune_python LIBRARY DESTINATION ${FLCTUNE_PYTHON_INSTALL_DIR} COMPONENT python)
