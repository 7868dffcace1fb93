# install.consumer: an outside project builds and runs against a staging
# install, with find_package(flctune) and with pkg-config (consumer_test.cmake).
# The consumer is compiled with this build's CMAKE_CXX_FLAGS: the installed
# libraries are static, so a sanitizer build's consumer needs its runtime.
add_test(NAME install.consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -DCXX=${CMAKE_CXX_COMPILER}
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties(install.consumer PROPERTIES LABELS install TIMEOUT 300)
