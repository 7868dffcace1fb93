# `cmake --install BUILD --prefix P`: the libraries, their public headers,
# the CLI, CMake package files and a pkg-config file.
#
#   P/include/flctune/<module>/*.hpp, P/include/flctune/config.hpp
#   P/lib/libflctune_<module>.a
#   P/bin/flctune
#   P/lib/cmake/flctune/flctuneConfig.cmake (+ ConfigVersion, Targets)
#       find_package(flctune 0.1 REQUIRED)  ->  flctune::core, ::sim, ::control, ::optimizers, ::apps (and ::base)
#   P/lib/pkgconfig/flctune.pc
#       c++ -std=c++17 main.cpp $(pkg-config --cflags --libs flctune)
#
# The libraries are static, so a consumer links their private dependencies
# too: flctuneConfig.cmake finds every one of them again (find_dependency),
# and flctune.pc lists them under Requires.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

get_property(flctune_modules GLOBAL PROPERTY FLCTUNE_MODULES)
set(flctune_install_targets "")
foreach(module ${flctune_modules})
  list(APPEND flctune_install_targets flctune_${module})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${module}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(FILES ${CMAKE_BINARY_DIR}/generated/flctune/config.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/flctune)
install(TARGETS ${flctune_install_targets} EXPORT flctuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS flctune RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

set(flctune_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/flctune)
install(EXPORT flctuneTargets NAMESPACE flctune:: DESTINATION ${flctune_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/flctuneConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/generated/flctuneConfig.cmake
                              INSTALL_DESTINATION ${flctune_cmake_dir})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/generated/flctuneConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/generated/flctuneConfig.cmake ${CMAKE_BINARY_DIR}/generated/flctuneConfigVersion.cmake
        DESTINATION ${flctune_cmake_dir})

# pkg-config: the libraries in link order (dependents first), then ours' dependencies.
set(FLCTUNE_PC_REQUIRES "nlohmann_json tomlplusplus box2d nlopt yaml-cpp libpng")
if(FLCTUNE_HAVE_MPI)
  string(APPEND FLCTUNE_PC_REQUIRES " ompi-cxx")
endif()
# The prefix relative to the .pc file, so the file stays right for any --prefix.
file(RELATIVE_PATH FLCTUNE_PC_TO_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
configure_file(${PROJECT_SOURCE_DIR}/cmake/flctune.pc.in ${CMAKE_BINARY_DIR}/generated/flctune.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/generated/flctune.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
