# tests/agents: one folder per agent library.
add_subdirectory(cas)
add_subdirectory(learning)
add_subdirectory(maps)
foreach(sub sentry navigational world_modeller agenda planner plan_sequencer manipulation)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
