# Fuzz harnesses, one per reader (tests/fuzz/README.md). Each is built:
#   - always (gcc or clang): fuzz_replay_<target> = the harness + replay_main.cpp,
#     and a ctest `fuzz.replay_<target>` that replays its seeds (the fixtures
#     and configs it reads) and tests/fuzz/regressions/<target>/ on every build;
#   - with -DFLCTUNE_FUZZ=ON (clang-14, scripts/fuzz): fuzz_<target>, linked
#     with libFuzzer (the sanitizers come from scripts/fuzz's CMAKE_CXX_FLAGS).
option(FLCTUNE_FUZZ "Build the libFuzzer harnesses (clang; see scripts/fuzz)" OFF)

set(S ${CMAKE_SOURCE_DIR})
set(F ${CMAKE_SOURCE_DIR}/tests/fixtures)
set(fuzz_fll_seeds ${F}/core/*.fll ${S}/configs/controllers/*.fll ${S}/tests/fuzz/seeds/fll/*)
set(fuzz_fis_seeds ${F}/core/*.fis ${F}/core/bad/fis/*)
set(fuzz_fcl_seeds ${F}/core/*.fcl ${F}/core/bad/fcl/*)
set(fuzz_json_seeds ${F}/core/*.json ${F}/core/bad/json/*)
set(fuzz_fld_seeds ${S}/tests/fuzz/seeds/fld/*)
set(fuzz_campaign_seeds ${S}/configs/campaigns/*.toml ${F}/apps/tiny.toml)
set(fuzz_scenario_set_seeds ${S}/configs/scenarios/*.toml ${F}/sim/scenarios/*.toml)
set(fuzz_robot_seeds ${S}/configs/robots/*.toml)
set(fuzz_controller_seeds ${S}/configs/controllers/*.toml ${F}/apps/tiny_controller.toml ${F}/apps/tiny_pipeline.toml)
set(fuzz_sdf_seeds ${F}/sim/scenarios/*.sdf)
set(fuzz_map_yaml_seeds ${F}/sim/scenarios/*.yaml)
set(fuzz_pgm_seeds ${F}/sim/scenarios/*.pgm)
set(fuzz_png_seeds ${F}/sim/scenarios/*.png)
set(fuzz_checkpoint_seeds ${S}/tests/fuzz/seeds/checkpoint/*)

set(fuzz_core_targets fll fis fcl json fld)
set(fuzz_sim_targets scenario_set robot sdf map_yaml pgm png)
set(fuzz_apps_targets campaign controller checkpoint)

foreach(target ${fuzz_core_targets} ${fuzz_sim_targets} ${fuzz_apps_targets})
  if(target IN_LIST fuzz_core_targets)
    set(lib flctune::core)
  elseif(target IN_LIST fuzz_sim_targets)
    set(lib flctune::sim)
  else()
    set(lib flctune::apps)
  endif()
  set(harness ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.cpp)
  file(GLOB seeds CONFIGURE_DEPENDS ${fuzz_${target}_seeds})
  # The seed list is written to a file (the replay driver reads directories
  # and files; scripts/fuzz copies the same seeds into the corpus).
  string(REPLACE ";" "\n" seed_lines "${seeds}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/seeds_${target}.txt "${seed_lines}\n")

  add_executable(fuzz_replay_${target} ${harness} replay_main.cpp)
  target_link_libraries(fuzz_replay_${target} PRIVATE ${lib} flctune_warnings)
  target_compile_definitions(fuzz_replay_${target} PRIVATE ${FLCTUNE_TEST_DEFS})
  add_test(NAME fuzz.replay_${target}
           COMMAND fuzz_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target} ${seeds})
  set_tests_properties(fuzz.replay_${target} PROPERTIES LABELS fuzz)

  if(FLCTUNE_FUZZ)
    add_executable(fuzz_${target} ${harness})
    target_link_libraries(fuzz_${target} PRIVATE ${lib} flctune_warnings)
    target_compile_definitions(fuzz_${target} PRIVATE ${FLCTUNE_TEST_DEFS})
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
