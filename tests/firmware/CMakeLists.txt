# tests/firmware: the controller composition (on CanHal + fake devices, on
# NullHal), its maths and config loader, and the marca-fw executable.
marca_add_gtest(marca_controller_test
  SOURCES controller_test.cpp kinematics_test.cpp config_test.cpp bus_recorder_test.cpp
  LIBS marca::controller marca::canhal marca::can marca::null_hal
  LABELS tsan)
if(TARGET marca_controller_test)
  target_include_directories(marca_controller_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../hal/canhal)
  target_compile_definitions(marca_controller_test PRIVATE MARCA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
if(TARGET marca-fw)
  marca_add_gtest(marca_fw_cli_test SOURCES fw_cli_test.cpp LIBS)
  if(TARGET marca_fw_cli_test)
    target_compile_definitions(marca_fw_cli_test PRIVATE MARCA_FW_PATH="$<TARGET_FILE:marca-fw>"
                                                         MARCA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    add_dependencies(marca_fw_cli_test marca-fw)
  endif()
endif()

# marca-fw under systemd: sd_notify, the watchdog feeder, and the unit file.
if(TARGET marca-fw AND TARGET marca::service)
  marca_add_gtest(marca_service_test SOURCES service_test.cpp LIBS marca::service)
  if(TARGET marca_service_test)
    target_compile_definitions(marca_service_test PRIVATE MARCA_FW_PATH="$<TARGET_FILE:marca-fw>")
    add_dependencies(marca_service_test marca-fw)
  endif()
  find_program(SYSTEMD_ANALYZE systemd-analyze)
  if(SYSTEMD_ANALYZE)
    # The shipped unit, with ExecStart pointing at this build's marca-fw.
    add_test(NAME SystemdUnitVerifies
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/verify_unit.sh ${CMAKE_SOURCE_DIR}/firmware/deploy/marca-fw.service
              $<TARGET_FILE:marca-fw> ${SYSTEMD_ANALYZE})
    set_tests_properties(SystemdUnitVerifies PROPERTIES TIMEOUT 60)
  endif()
endif()

# marca-fw end to end over kernel SocketCAN, inside user-mode Linux (the host
# kernel may have no CAN): ctest sees one test, MarcaFwUml; 77 (no UML) = skip.
if(TARGET marca-fw AND NOT MARCA_FAST_TESTS_ONLY)
  add_executable(test_fw_uml fw_uml_test.cpp)
  target_link_libraries(test_fw_uml PRIVATE marca::canhal marca::can GTest::gtest GTest::gtest_main Threads::Threads)
  target_include_directories(test_fw_uml PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../hal/canhal)
  target_compile_definitions(test_fw_uml PRIVATE MARCA_FW_PATH="$<TARGET_FILE:marca-fw>")
  marca_defaults(test_fw_uml)
  add_dependencies(test_fw_uml marca-fw)
  set_target_properties(test_fw_uml PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  set_property(GLOBAL APPEND PROPERTY MARCA_TEST_TARGETS test_fw_uml)
  add_test(NAME MarcaFwUml
    COMMAND sh ${CMAKE_SOURCE_DIR}/tests/hal/can/uml/run_uml_tests.sh $<TARGET_FILE:test_fw_uml>
            ${CMAKE_CURRENT_BINARY_DIR}/uml_work 240)
  set_tests_properties(MarcaFwUml PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS "uml")
endif()

# The team as marca-fw hosts it.
add_subdirectory(team)

# SITL: marca-fw drives the virtual chair over vcan (inside user-mode Linux).
add_subdirectory(sitl)

# acl.log sequence diagrams (marca::seqdiag, marca seqdiag).
add_subdirectory(seqdiag)

# `marca experiment` (marca::experiment).
add_subdirectory(experiment)
