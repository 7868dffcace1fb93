# The consumer-project test (ctest: install.consumer):
#   1. cmake --install BUILD --prefix STAGE (a fresh staging prefix);
#   2. configures and builds tests/install/consumer against STAGE with
#      find_package(flctune), and runs it;
#   3. builds the same main.cpp with `pkg-config --cflags --libs flctune`
#      from STAGE/lib/pkgconfig, and runs it;
#   4. checks both print, per episode, the outcome and the time of the
#      installed `STAGE/bin/flctune eval --no-noise --json`.
# Variables: BUILD_DIR, SOURCE_DIR, WORK_DIR, CXX, CXX_FLAGS (the build's
# CMAKE_CXX_FLAGS, e.g. the sanitize preset's -fsanitize=...).
set(stage ${WORK_DIR}/stage)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${stage})
foreach(f lib/cmake/flctune/flctuneConfig.cmake lib/cmake/flctune/flctuneConfigVersion.cmake
          lib/cmake/flctune/flctuneTargets.cmake lib/pkgconfig/flctune.pc bin/flctune
          include/flctune/config.hpp include/flctune/sim/episode.hpp include/flctune/control/fuzzy_controller.hpp
          include/flctune/apps/controller_file.hpp lib/libflctune_control.a)
  if(NOT EXISTS ${stage}/${f})
    message(FATAL_ERROR "the install lacks ${f}")
  endif()
endforeach()

set(controller ${SOURCE_DIR}/configs/controllers/paper_handmade.fll)
set(scenarios "room:count=3,seed=4")
run(${stage}/bin/flctune eval ${controller} --scenarios ${scenarios} --no-noise --json - --quiet)
string(JSON n LENGTH "${out}" episodes)
set(expected "")
math(EXPR last "${n} - 1")
foreach(i RANGE ${last})
  string(JSON outcome GET "${out}" episodes ${i} outcome)
  string(JSON time GET "${out}" episodes ${i} time_s)
  list(APPEND expected "${i} ${outcome} ${time}")
endforeach()

# Times are compared as numbers: the JSON and the consumer print them differently.
function(check_consumer_output label text)
  string(REGEX REPLACE "^flctune [^\n]*\n" "" body "${text}")
  string(STRIP "${body}" body)
  string(REPLACE "\n" ";" lines "${body}")
  list(LENGTH lines got)
  if(NOT got EQUAL n)
    message(FATAL_ERROR "${label}: ${got} episodes, eval has ${n}:\n${text}")
  endif()
  foreach(i RANGE ${last})
    list(GET lines ${i} line)
    list(GET expected ${i} want)
    string(REPLACE " " ";" l "${line}")
    string(REPLACE " " ";" w "${want}")
    list(GET l 1 got_outcome)
    list(GET w 1 want_outcome)
    list(GET l 2 got_time)
    list(GET w 2 want_time)
    if(NOT got_outcome STREQUAL want_outcome OR NOT got_time EQUAL want_time)
      message(FATAL_ERROR "${label}: episode ${i}: '${line}', eval says '${want}'")
    endif()
  endforeach()
  message(STATUS "${label}: ${n} episodes as flctune eval")
endfunction()

# 2. CMake.
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/consumer -B ${WORK_DIR}/cmake-build
    -DCMAKE_PREFIX_PATH=${stage} -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX} "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}")
run(${CMAKE_COMMAND} --build ${WORK_DIR}/cmake-build)
run(${WORK_DIR}/cmake-build/consumer ${controller} ${scenarios})
check_consumer_output("find_package(flctune)" "${out}")

# 3. pkg-config.
set(ENV{PKG_CONFIG_PATH} ${stage}/lib/pkgconfig)
run(pkg-config --cflags --libs flctune)
string(STRIP "${out}" flags)
separate_arguments(flags UNIX_COMMAND "${flags}")
separate_arguments(build_flags UNIX_COMMAND "${CXX_FLAGS}")
run(${CXX} -std=c++17 -O1 ${build_flags} ${SOURCE_DIR}/tests/install/consumer/main.cpp -o ${WORK_DIR}/consumer-pc ${flags})
run(${WORK_DIR}/consumer-pc ${controller} ${scenarios})
check_consumer_output("pkg-config flctune" "${out}")
