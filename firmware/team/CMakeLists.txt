# marca::team: the MARCA agents composed for the controller's agents slot
# (marca-fw and the simulator host both run it). world_files converts the
# map and places files into the agents' WorldModel (ODE-free loaders).
add_library(marca_team STATIC
  src/team.cpp
  src/world_files.cpp
  src/chair_team.cpp
)
add_library(marca::team ALIAS marca_team)
target_include_directories(marca_team PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_team PUBLIC marca::agents marca::controller marca::hmi marca::maps marca::rt Threads::Threads)
marca_defaults(marca_team STRICT)
