# base: header-only primitives every module may use (counter-based random
# streams, atomic files, the line of a JSON error).
flctune_module(NAME base DEPS nlohmann_json::nlohmann_json)
