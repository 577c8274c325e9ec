# marca::sim_runner: hosts the unchanged controller (marca::controller on
# CanHal) against the emulated devices on a VirtualBus, in lockstep or in real
# time, injects the scenario's faults and writes the run's outputs. `marca sim`
# is its command line. The same simulator side (sim_side.cpp) runs alone on a
# SocketCAN interface for `marca chair` (chair.cpp, gateway.cpp: SITL, the
# controller being marca-fw in another process). Host tool only: marca-fw
# never links it.
add_library(marca_sim_runner
  src/bridge_port.cpp
  src/chair.cpp
  src/decision_trace.cpp
  src/gateway.cpp
  src/grid_path.cpp
  src/mission.cpp
  src/outputs.cpp
  src/sim_side.cpp
)
add_library(marca::sim_runner ALIAS marca_sim_runner)
target_include_directories(marca_sim_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_sim_runner
  PUBLIC marca::controller marca::team marca::seqdiag marca::canhal marca::sim marca::sim_devices marca::sim_human marca::can
         marca::rt marca::acl
  PRIVATE marca::version nlohmann_json::nlohmann_json Threads::Threads)
# Where the shipped scenarios and the plot script are found when the
# executable's own location does not lead to them (an installed binary).
target_compile_definitions(marca_sim_runner PRIVATE MARCA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
marca_defaults(marca_sim_runner STRICT)
