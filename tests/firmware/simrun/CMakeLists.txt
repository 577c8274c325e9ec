# tests/firmware/simrun: the mission runner end to end (lockstep missions,
# determinism, one scenario per injected fault, CLI errors of `marca sim`),
# and `marca chair` (the SocketCAN gateway, its CLI, the chair on an
# in-process port with the controller in a thread).
if(TARGET marca::sim_runner)
  marca_add_gtest(marca_sim_runner_test
    SOURCES mission_test.cpp parts_test.cpp chair_test.cpp
    LIBS marca::sim_runner nlohmann_json::nlohmann_json)
  if(TARGET marca_sim_runner_test)
    target_compile_definitions(marca_sim_runner_test PRIVATE
      MARCA_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      SIMRUN_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
      MARCA_PATH="$<TARGET_FILE:marca>")
    add_dependencies(marca_sim_runner_test marca)
  endif()
endif()

# RealWorld: one mission through each SLAM-like world (sim/worlds/README.md).
if(TARGET marca::sim_runner)
  marca_add_gtest(marca_realworld_test SOURCES realworld_test.cpp
    LIBS marca::sim_runner nlohmann_json::nlohmann_json)
  if(TARGET marca_realworld_test)
    target_compile_definitions(marca_realworld_test PRIVATE MARCA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endif()
endif()
