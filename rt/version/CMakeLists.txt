# marca::version: the version text every binary reports (marca/version.hpp),
# regenerated at each build from project() and `git describe`.
set(_version_cpp ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_custom_target(marca_version_gen
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${_version_cpp}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/toolchain/cmake/MarcaVersionGen.cmake
  BYPRODUCTS ${_version_cpp}
  COMMENT "version text (git describe)"
  VERBATIM)
add_library(marca_version STATIC ${_version_cpp})
add_dependencies(marca_version marca_version_gen)
add_library(marca::version ALIAS marca_version)
target_include_directories(marca_version PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
marca_defaults(marca_version)
