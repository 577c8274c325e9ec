# marca-bench: every performance claim of the project, as Google Benchmark
# cases with their named peer in the same binary (see docs/benchmarks.md).
find_package(benchmark REQUIRED)
find_package(Boost REQUIRED)
file(GLOB _bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(marca-bench ${_bench_sources})
target_link_libraries(marca-bench PRIVATE benchmark::benchmark benchmark::benchmark_main
  Boost::headers nlohmann_json::nlohmann_json marca::rt marca::acl Threads::Threads)
# The simulator and mission benchmarks need the libraries they measure.
foreach(lib marca::sim marca::sim_runner marca::world_modeller marca::planner marca::navigational marca::sentry)
  if(TARGET ${lib})
    target_link_libraries(marca-bench PRIVATE ${lib})
  endif()
endforeach()
marca_defaults(marca-bench)

# The planner's ratio against Boost.Graph's astar_search is printed on every
# test run (one repetition; the figure itself is a median of toolchain/bench-ratios.sh's
# default five, quoted in docs/benchmarks.md). No timing is asserted: only that
# both searches ran on the same grid and the ratio line came out.
add_test(NAME BenchPlannerRatioAgainstBoostGraph
  COMMAND ${CMAKE_SOURCE_DIR}/toolchain/bench-ratios.sh --bench $<TARGET_FILE:marca-bench>
          --repetitions 1 --filter "Planner/(Ours|BoostAStar|Deployed)")
set_tests_properties(BenchPlannerRatioAgainstBoostGraph PROPERTIES
  PASS_REGULAR_EXPRESSION "Planner/Ours/4M[^\n]*x  \\(time"
  TIMEOUT 300 RUN_SERIAL TRUE)
