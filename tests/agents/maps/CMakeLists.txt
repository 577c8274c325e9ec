# marca::maps: the ODE-free world-file loaders (PGM, map_server YAML, places).
marca_add_gtest(maps_test
  SOURCES pgm_test.cpp map_test.cpp places_test.cpp
  LIBS marca::maps)
if(TARGET maps_test)
  target_compile_definitions(maps_test PRIVATE MARCA_SIM_DIR="${CMAKE_SOURCE_DIR}/sim")
endif()
