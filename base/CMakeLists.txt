# base: header-only primitives every module may use: counter-based random
# streams, atomic files, ParseError, exact number text, the line of a JSON
# error, the TOML reader and field tables.
flctune_module(NAME base DEPS tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
