# sim/: the simulated world and the chair's physics.
#   marca::sim_world  scenario files (on top of marca::maps, the ODE-free map and
#                     places loaders in agents/maps that the chair uses too).
#   marca::sim        the ODE chair, world geometry, people, doors and the laser.
find_package(yaml-cpp REQUIRED)

add_library(marca_sim_world
  src/scenario.cpp)
add_library(marca::sim_world ALIAS marca_sim_world)
target_include_directories(marca_sim_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_sim_world PUBLIC marca::maps PRIVATE yaml-cpp)
marca_defaults(marca_sim_world STRICT)

# ODE is required, except in a fuzz-only build (which needs only sim_world).
find_package(PkgConfig REQUIRED)
if(MARCA_BUILD_FUZZ AND NOT MARCA_BUILD_TESTS)
  pkg_check_modules(ODE IMPORTED_TARGET ode)
  if(NOT ODE_FOUND)
    message(STATUS "sim: ODE not found; building marca::sim_world only")
  endif()
else()
  pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
endif()

if(ODE_FOUND)
  add_library(marca_sim
    src/world.cpp
    src/laser.cpp)
  add_library(marca::sim ALIAS marca_sim)
  target_include_directories(marca_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(marca_sim PUBLIC marca::sim_world marca::hal_api PRIVATE PkgConfig::ODE)
  marca_defaults(marca_sim STRICT)
endif()

# Generator of the default world (sim/worlds/lab); the generated files are
# committed, this only regenerates them: cmake --build <dir> --target marca_sim_lab_world
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_FOUND)
  add_custom_target(marca_sim_lab_world
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/gen_lab_world.py
            --out ${CMAKE_CURRENT_SOURCE_DIR}/worlds/lab
    COMMENT "Regenerating sim/worlds/lab")
endif()

# A local copy of the simulator benchmark, until marca-bench links marca::sim.
if(MARCA_BUILD_BENCH AND TARGET marca_sim)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(marca-sim-bench ${CMAKE_CURRENT_SOURCE_DIR}/../tests/bench/bench_sim.cpp)
    target_link_libraries(marca-sim-bench PRIVATE marca::sim benchmark::benchmark benchmark::benchmark_main)
    marca_defaults(marca-sim-bench)
  endif()
endif()

# Device emulators on the virtual CAN bus (sim/devices), owned separately.
# They need the CAN stack (hal/can), absent from sim-only builds.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/devices/CMakeLists.txt AND TARGET marca::can)
  add_subdirectory(devices)
endif()
