# marca::maps: the world files the chair and the simulator both load, with no
# ODE and no simulator code: ROS map_server maps (YAML + PGM), the occupancy
# grid, box merging, the distance field and the places file (docs/world-format.md).
# The World Modeller's map (firmware/team), the simulator's world (sim/) and the
# fuzz harnesses link it. yaml_util.hpp is shared with sim/'s scenario loader.
find_package(yaml-cpp REQUIRED)
add_library(marca_maps STATIC
  src/pgm.cpp
  src/map.cpp
  src/places.cpp
  src/yaml_util.cpp)
add_library(marca::maps ALIAS marca_maps)
target_include_directories(marca_maps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_maps PUBLIC yaml-cpp)
marca_defaults(marca_maps STRICT)
