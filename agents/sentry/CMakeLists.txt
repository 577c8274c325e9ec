# marca::sentry: the Sentry Agent (reflexes, voluntary caps, inhibition) on the CAS.
if(NOT TARGET marca_world_types)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../world ${CMAKE_CURRENT_BINARY_DIR}/world)
endif()
add_library(marca_sentry STATIC
  src/sentry.cpp
  src/sentry_agent.cpp
)
add_library(marca::sentry ALIAS marca_sentry)
target_include_directories(marca_sentry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_sentry PUBLIC marca::cas marca::acl marca::hal_api marca::world_types)
marca_defaults(marca_sentry STRICT)
