# agents/: the MARCA agents on the Common Agent Structure (issue 5).
# marca::cas is the CAS itself; marca::agents is the umbrella that links
# every agent library in this folder.
add_library(marca_cas STATIC
  cas/src/agent.cpp
  cas/src/bridge.cpp
  cas/src/fact.cpp
  cas/src/iai.cpp
  cas/src/ontology.cpp
  cas/src/selector.cpp
  cas/src/skb.cpp
)
add_library(marca::cas ALIAS marca_cas)
target_include_directories(marca_cas PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cas/include)
target_link_libraries(marca_cas PUBLIC marca::acl marca::rt)
marca_defaults(marca_cas STRICT)

add_library(marca_agents INTERFACE)
add_library(marca::agents ALIAS marca_agents)
target_link_libraries(marca_agents INTERFACE marca::cas marca::acl marca::rt)

# Concrete agents, one folder each (each defines marca::<name>); the umbrella links them.
add_subdirectory(maps)  # world files (ODE-free), for the team and the simulator
foreach(sub learning sentry navigational world_modeller agenda planner plan_sequencer manipulation)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
    target_link_libraries(marca_agents INTERFACE marca::${sub})
  endif()
endforeach()
