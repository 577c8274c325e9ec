# marca::controller: the controller composition (executive + CycleIo over a Hal +
# control tasks) that marca-fw runs on the chair and the simulator hosts in
# lockstep, plus the firmware configuration file loader and the bus recorder.
find_package(yaml-cpp REQUIRED)
add_library(marca_controller
  src/kinematics.cpp
  src/safety.cpp
  src/controller.cpp
  src/config_file.cpp
  src/bus_recorder.cpp
)
add_library(marca::controller ALIAS marca_controller)
target_include_directories(marca_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_controller PUBLIC marca::rt marca::hal_api marca::canhal marca::can Threads::Threads PRIVATE yaml-cpp)
marca_defaults(marca_controller STRICT)

# marca::service: marca-fw as a systemd service (sd_notify through libsystemd,
# the watchdog feeder). Only marca-fw and its tests link it; the simulator
# and the host tools do not need libsystemd.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(marca_service STATIC src/service.cpp)
add_library(marca::service ALIAS marca_service)
target_include_directories(marca_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_service PUBLIC marca::rt Threads::Threads PRIVATE PkgConfig::LIBSYSTEMD)
marca_defaults(marca_service STRICT)
