# marca::experiment: the harness of `marca experiment` (Figs 6 and 7 of the
# MARCA paper): world variants, the learners of marca::learning against the
# intuitive rule over simulated missions (marca::sim_runner), shard files,
# results.json, the goal checks and the plots. Host tool only.
add_library(marca_experiment
  src/app.cpp
  src/config.cpp
  src/episode.cpp
  src/plots.cpp
  src/policy.cpp
  src/results.cpp
  src/run.cpp
  src/stats.cpp
  src/variant.cpp
)
add_library(marca::experiment ALIAS marca_experiment)
target_include_directories(marca_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_experiment PRIVATE marca::version)
target_link_libraries(marca_experiment
  PUBLIC marca::sim_runner marca::learning marca::cas marca::sim CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads)
marca_defaults(marca_experiment STRICT)
