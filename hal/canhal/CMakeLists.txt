# marca::canhal: the Hal backend of the real chair (and of the simulator's
# bus): a CanPort, the CANopen master and the device decoders behind marca::hal::Hal.
add_library(marca_canhal src/device_layout.cpp src/can_hal.cpp)
add_library(marca::canhal ALIAS marca_canhal)
target_include_directories(marca_canhal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_canhal PUBLIC marca::hal_api marca::canopen marca::devices marca::hmi marca::rt)
marca_defaults(marca_canhal STRICT)
