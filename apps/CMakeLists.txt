# apps: the campaign layer (objective = core + sim, statistics, reports) and the flctune CLI.
flctune_module(NAME apps DEPS flctune::core flctune::sim flctune::control flctune::optimizers tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(flctune ${cli_sources})
target_include_directories(flctune PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(flctune PRIVATE flctune::apps CLI11::CLI11 flctune_warnings)
