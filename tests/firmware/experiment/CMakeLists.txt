# tests/firmware/experiment: the `marca experiment` harness. The fast suite
# runs on a fake episode runner (deterministic, milliseconds); the "small
# experiment" runs real simulated missions (label experiment, ~minutes).
if(TARGET marca::experiment)
  marca_add_gtest(marca_experiment_test
    SOURCES config_test.cpp stats_test.cpp results_test.cpp variant_test.cpp cli_test.cpp policy_test.cpp
            fuzz_replay_test.cpp fuzz_experiment_shard.cpp
    LIBS marca::experiment nlohmann_json::nlohmann_json)
  if(TARGET marca_experiment_test)
    target_compile_definitions(marca_experiment_test PRIVATE
      MARCA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      EXPERIMENT_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
      MARCA_PATH="$<TARGET_FILE:marca>")
    add_dependencies(marca_experiment_test marca)
  endif()
  marca_add_gtest(marca_experiment_small_test
    SOURCES small_experiment_test.cpp
    LIBS marca::experiment nlohmann_json::nlohmann_json
    LABELS experiment
    TIMEOUT 600)
  if(TARGET marca_experiment_small_test)
    target_compile_definitions(marca_experiment_small_test PRIVATE MARCA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endif()
endif()
