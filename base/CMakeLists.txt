# base: header-only primitives every module may use: counter-based random
# streams, ParseError, exact number text, the TOML reader and field tables.
flctune_module(NAME base DEPS tomlplusplus::tomlplusplus)
