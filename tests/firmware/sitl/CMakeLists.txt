# SITL: marca-fw (the chair's binary, unchanged) drives `marca chair` (the ODE
# world and the emulated devices) over kernel vcan inside user-mode Linux.
# ctest sees one test, SitlUml; 77 (no UML) = skip. MARCA_SITL_KILLS sets how
# many kill -9 moments Sitl.Kill9ToStandstillAtRandomMoments measures (CI: 10;
# the closing note's figure comes from MARCA_SITL_KILLS=30 MARCA_UML_MEM=1024M sh
# tests/hal/can/uml/run_uml_tests.sh build/default/tests/test_sitl_uml DIR 1500 --gtest_filter='*Standstill*').
if(MARCA_FAST_TESTS_ONLY OR NOT TARGET marca-fw OR NOT TARGET marca::sim_runner)
  return()
endif()
add_executable(test_sitl_uml sitl_uml_test.cpp)
target_link_libraries(test_sitl_uml PRIVATE GTest::gtest GTest::gtest_main Threads::Threads)
target_compile_definitions(test_sitl_uml PRIVATE MARCA_FW_PATH="$<TARGET_FILE:marca-fw>"
                                                 MARCA_PATH="$<TARGET_FILE:marca>"
                                                 MARCA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
marca_defaults(test_sitl_uml)
add_dependencies(test_sitl_uml marca-fw marca)
set_target_properties(test_sitl_uml PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
set_property(GLOBAL APPEND PROPERTY MARCA_TEST_TARGETS test_sitl_uml)
add_test(NAME SitlUml
  COMMAND env MARCA_UML_MEM=1024M MARCA_SITL_KILLS=10 sh ${CMAKE_SOURCE_DIR}/tests/hal/can/uml/run_uml_tests.sh
          $<TARGET_FILE:test_sitl_uml> ${CMAKE_CURRENT_BINARY_DIR}/uml_work 1500)
# Alone: a second user-mode Linux or a heavy test beside it stalls the one-CPU
# guest's real-time processes for whole cycles.
set_tests_properties(SitlUml PROPERTIES TIMEOUT 1600 SKIP_RETURN_CODE 77 LABELS "uml;sitl" RUN_SERIAL TRUE)
