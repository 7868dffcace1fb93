# sim: Box2D world, TurtleBot2 drive, depth sensor, scenarios, episodes, metrics, SVG.
# Box2D stays private: its headers never appear in sim's public headers.
flctune_module(NAME sim DEPS flctune::base tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX
                        PRIVATE_DEPS box2d::box2d)
# PNG maps (map_import.cpp, sim-scenarios): libpng-dev.
find_package(PNG REQUIRED)
target_link_libraries(flctune_sim PRIVATE PNG::PNG)
# map_server YAML (map_import.cpp): libyaml-cpp-dev.
find_package(yaml-cpp REQUIRED)
target_link_libraries(flctune_sim PRIVATE yaml-cpp)
