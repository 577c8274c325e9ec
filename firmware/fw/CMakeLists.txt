# marca-fw: the controller the chair runs. SocketCAN + CanHal + the controller
# composition; links no simulator code and no ODE (tests/firmware checks it).
add_executable(marca-fw main.cpp)
target_link_libraries(marca-fw PRIVATE marca::version marca::service marca::team marca::controller marca::canhal marca::can marca::rt
  CLI11::CLI11 Threads::Threads)
marca_defaults(marca-fw)
install(TARGETS marca-fw RUNTIME DESTINATION bin)
install(FILES ${CMAKE_SOURCE_DIR}/firmware/config/default.yaml DESTINATION etc/marca RENAME marca-fw.yaml)
