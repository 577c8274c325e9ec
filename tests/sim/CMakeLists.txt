# Simulator tests: the scenario files and the lab world (maps and places are
# tested with their loaders in tests/agents/maps), and the
# ODE chair, world and laser.
set(_sim_dir ${CMAKE_CURRENT_SOURCE_DIR}/../../sim)
marca_add_gtest(sim_world_test
  SOURCES scenario_test.cpp lab_world_test.cpp
  LIBS marca::sim_world)
target_compile_definitions(sim_world_test PRIVATE MARCA_SIM_DIR="${_sim_dir}")
if(TARGET marca_sim)
  marca_add_gtest(sim_physics_test
    SOURCES chair_test.cpp laser_test.cpp
    LIBS marca::sim)
  target_compile_definitions(sim_physics_test PRIVATE MARCA_SIM_DIR="${_sim_dir}")
endif()
