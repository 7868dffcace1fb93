# ros.closed_loop: rostest (a master, both nodes) on 5 rooms without noise,
# against `flctune eval --no-noise` (closed_loop_test.py). Without ROS it
# is reported as skipped. Added from tests/CMakeLists.txt.
set(ros_package_dir ${CMAKE_BINARY_DIR}/ros/flctune_ros)
if(FLCTUNE_HAVE_ROS AND FLCTUNE_ROSTEST)
  set(FLCTUNE_ROS_TEST_CONTROLLER ${PROJECT_SOURCE_DIR}/configs/controllers/paper_handmade.fll)
  set(FLCTUNE_ROS_TEST_SCENARIOS "room:count=5,seed=25")  # success, collision, collision, timeout, success
  set(FLCTUNE_ROS_TEST_RESULT ${CMAKE_BINARY_DIR}/ros/ros_home/closed_loop.json)
  file(COPY closed_loop_test.py DESTINATION ${ros_package_dir}/test
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  configure_file(closed_loop.test.in ${ros_package_dir}/test/closed_loop.test.in @ONLY)
  file(GENERATE OUTPUT ${ros_package_dir}/test/closed_loop.test INPUT ${ros_package_dir}/test/closed_loop.test.in)
  add_test(NAME ros.closed_loop
           COMMAND sh -c "rm -f \"$1\" && shift && exec \"$@\"" sh ${FLCTUNE_ROS_TEST_RESULT}
                   ${CMAKE_COMMAND} -E env ROS_PACKAGE_PATH=${CMAKE_BINARY_DIR}/ros ROS_HOME=${CMAKE_BINARY_DIR}/ros/ros_home
                   ${FLCTUNE_ROSTEST} --text ${ros_package_dir}/test/closed_loop.test)
  set_tests_properties(ros.closed_loop PROPERTIES LABELS ros TIMEOUT 300)
else()
  add_test(NAME ros.closed_loop COMMAND ${CMAKE_COMMAND} -E echo "skipped: built without ROS (FLCTUNE_WITH_ROS=${FLCTUNE_WITH_ROS})")
  set_tests_properties(ros.closed_loop PROPERTIES LABELS ros SKIP_REGULAR_EXPRESSION "skipped:")
endif()
