# Tests of the device emulators (against the real CANopen master on a
# VirtualBus) and of the simulated person. No timed assertions: every time is
# the fake clock's.
marca_add_gtest(sim_devices_test
  SOURCES drive_test.cpp laser_test.cpp bms_test.cpp person_test.cpp
  LIBS marca::sim_devices marca::sim_human marca::canopen marca::devices marca::hmi)
target_compile_definitions(sim_devices_test PRIVATE MARCA_SIM_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../../sim")

# The controller's CAN HAL against the emulators (when canhal is in the tree).
if(TARGET marca_canhal)
  marca_add_gtest(sim_devices_canhal_test
    SOURCES canhal_integration_test.cpp
    LIBS marca::sim_devices marca::canhal marca::can marca::rt)
endif()

# Own executable: it replaces global operator new/delete and malloc
# (tests/support/alloc_counter.hpp).
marca_add_gtest(sim_devices_alloc_test
  SOURCES alloc_test.cpp
  LIBS marca::sim_devices marca::sim_human marca::canopen)
