# firmware/: marca is the host tool (subcommands); marca-fw (firmware/fw) is the
# controller the chair runs and links no simulator code; firmware/core is the
# controller composition both of them host, firmware/team the MARCA agents in
# its agents slot; firmware/simrun hosts it on the
# simulator for `marca sim` (host tool only).
foreach(sub core team fw simrun experiment)
  if(sub STREQUAL "simrun" AND NOT TARGET marca::sim)
    continue()  # the chair build (MARCA_WITH_SIM=OFF) has no simulator
  endif()
  if(sub STREQUAL "experiment" AND NOT (TARGET marca::sim_runner AND TARGET marca::learning))
    continue()  # `marca experiment` needs the simulated missions and the learners
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
add_subdirectory(seqdiag)  # acl.log sequence diagrams, for `marca seqdiag`

add_executable(marca
  marca/main.cpp
  marca/cmd_demo.cpp
  marca/cmd_acl.cpp
  marca/cmd_rt_latency.cpp
  marca/cmd_sniff.cpp
  marca/cmd_bus_load.cpp
)
target_sources(marca PRIVATE marca/cmd_seqdiag.cpp)
target_link_libraries(marca PRIVATE marca::seqdiag)
# `marca sim` exists only where the simulator is built (not in the chair build).
if(TARGET marca::sim_runner)
  target_sources(marca PRIVATE marca/cmd_sim.cpp marca/cmd_chair.cpp)
  target_compile_definitions(marca PRIVATE MARCA_HAVE_SIM=1)
endif()
if(TARGET marca::experiment)
  target_sources(marca PRIVATE marca/cmd_experiment.cpp)
  target_link_libraries(marca PRIVATE marca::experiment)
  target_compile_definitions(marca PRIVATE MARCA_HAVE_EXPERIMENT=1)
endif()
target_link_libraries(marca PRIVATE marca::version CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
# Link every MARCA library the tree provides (each folder adds its own).
foreach(lib marca::rt marca::acl marca::hal_api marca::can marca::canopen marca::devices
            marca::sniff marca::agents marca::canhal marca::controller marca::sim
            marca::sim_world marca::sim_devices marca::hmi marca::sim_human marca::team marca::sim_runner)
  if(TARGET ${lib})
    target_link_libraries(marca PRIVATE ${lib})
  endif()
endforeach()
marca_defaults(marca)
