# rt/: the real-time core. marca::rt is the executive, clocks, timing and
# supervision; marca::acl (rt/acl) is the ACL message, its rings and codec.
add_library(marca_rt STATIC
  src/clock.cpp
  src/executive.cpp
  src/histogram.cpp
  src/report.cpp
  src/rt_setup.cpp
  src/supervision.cpp
)
add_library(marca::rt ALIAS marca_rt)
target_include_directories(marca_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_rt PUBLIC Threads::Threads)
marca_defaults(marca_rt STRICT)

add_subdirectory(acl)
add_subdirectory(version)
