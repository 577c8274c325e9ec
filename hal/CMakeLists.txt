# hal/: the hardware boundary. include/marca/hal holds interfaces only; each
# backend and protocol engine is a library of its own beside the others.
add_library(marca_hal_api INTERFACE)
add_library(marca::hal_api ALIAS marca_hal_api)
# The snapshot carries the human channel's plain message structs (hmi.hpp and
# the device ids/reject enums it names); only their declarations are used here.
target_include_directories(marca_hal_api INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_SOURCE_DIR}/hmi/include ${CMAKE_CURRENT_SOURCE_DIR}/devices/include)
target_link_libraries(marca_hal_api INTERFACE marca::rt)

foreach(sub can canopen devices canhal null hmi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
