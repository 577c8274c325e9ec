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
