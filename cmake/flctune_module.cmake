# flctune_module(NAME <name> [DEPS <targets...>] [PRIVATE_DEPS <targets...>])
# One library per module: public headers in <name>/include/flctune/<name>/,
# sources in <name>/src/*.cpp (globbed, so adding a file needs no CMake edit).
# PRIVATE_DEPS are implementation details (e.g. Box2D behind sim's PIMPL).
# The include paths are the tree's while building and <prefix>/include once
# installed; every module is recorded in the global FLCTUNE_MODULES for the
# install rules.
function(flctune_module)
  cmake_parse_arguments(M "" "NAME" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  set(target flctune_${M_NAME})
  if(sources)
    add_library(${target} STATIC ${sources})
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
                                                $<INSTALL_INTERFACE:include>
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(${target} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS} $<BUILD_INTERFACE:flctune_warnings>)
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
                                                   $<INSTALL_INTERFACE:include>)
    target_link_libraries(${target} INTERFACE ${M_DEPS})
  endif()
  add_library(flctune::${M_NAME} ALIAS ${target})
  # Installed as flctune::<name> (cmake/flctune_install.cmake), the same name as in this tree.
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${M_NAME})
  set_property(GLOBAL APPEND PROPERTY FLCTUNE_MODULES ${M_NAME})
endfunction()
