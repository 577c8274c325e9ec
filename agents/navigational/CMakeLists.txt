# marca::navigational: the Navigational Agent (VFH+, pure pursuit, human
# guidance, the five state factors) on the CAS.
add_library(marca_navigational STATIC
  src/vfh.cpp
  src/pure_pursuit.cpp
  src/factors.cpp
  src/nav_agent.cpp
  src/local_planner.cpp
)
add_library(marca::navigational ALIAS marca_navigational)
target_include_directories(marca_navigational PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_navigational PUBLIC marca::cas marca::acl marca::hal_api marca::hmi marca::world_types marca::learning marca::planner)
marca_defaults(marca_navigational STRICT)
