# libFuzzer harnesses, built with clang -fsanitize=fuzzer,address,undefined.
# Each harness links the library it exercises. Seed corpora live in
# tests/fuzz/corpus/<name without fuzz_>/; toolchain/fuzz.sh runs every one.
# `cmake --build --preset fuzz --target marca_fuzzers` builds only these.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MARCA_BUILD_FUZZ needs clang (use the 'fuzz' preset)")
endif()
add_custom_target(marca_fuzzers)

# marca_add_fuzzer(NAME SOURCE LIBS [INCLUDES dirs]): a harness is skipped (with
# a note) when this configuration does not build the library it needs.
function(marca_add_fuzzer name source)
  cmake_parse_arguments(ARG "" "" "LIBS;INCLUDES" ${ARGN})
  foreach(lib ${ARG_LIBS})
    if(NOT TARGET ${lib})
      message(STATUS "fuzz: ${name} skipped, ${lib} is not built here")
      return()
    endif()
  endforeach()
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${ARG_INCLUDES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -g)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(marca_fuzzers ${name})
endfunction()

set(_t ${CMAKE_SOURCE_DIR}/tests)
marca_add_fuzzer(fuzz_acl ${_t}/fuzz/fuzz_acl.cpp LIBS marca::acl)
marca_add_fuzzer(fuzz_candump ${_t}/fuzz/fuzz_candump.cpp LIBS marca::can)
marca_add_fuzzer(fuzz_pcap ${_t}/fuzz/fuzz_pcap.cpp LIBS marca::can)
marca_add_fuzzer(fuzz_dbc ${_t}/fuzz/fuzz_dbc.cpp LIBS marca::sniff)
marca_add_fuzzer(fuzz_pgm ${_t}/fuzz/fuzz_pgm.cpp LIBS marca::maps)
# Harnesses that live beside the fakes they use:
marca_add_fuzzer(fuzz_canopen ${_t}/hal/canopen/fuzz_canopen.cpp LIBS marca::canopen
  INCLUDES ${_t}/hal/canopen)
marca_add_fuzzer(fuzz_hmi ${_t}/hal/hmi/fuzz_hmi.cpp LIBS marca::hmi)
marca_add_fuzzer(fuzz_drive ${_t}/sim/devices/fuzz_drive.cpp LIBS marca::sim_devices)
marca_add_fuzzer(fuzz_canhal ${_t}/hal/canhal/fuzz_canhal.cpp LIBS marca::canhal marca::can
  INCLUDES ${_t}/hal/canhal)
marca_add_fuzzer(fuzz_fw_config ${_t}/firmware/fuzz_fw_config.cpp LIBS marca::controller)
marca_add_fuzzer(fuzz_seqdiag ${_t}/fuzz/fuzz_seqdiag.cpp LIBS marca::seqdiag INCLUDES ${_t}/firmware/seqdiag)
marca_add_fuzzer(fuzz_cas_bridge ${_t}/agents/cas/fuzz_cas_bridge.cpp LIBS marca::cas marca::acl)
marca_add_fuzzer(fuzz_learner_file ${_t}/agents/learning/fuzz_learner_file.cpp LIBS marca::learning)
if(TARGET marca::experiment)
  marca_add_fuzzer(fuzz_experiment_shard ${_t}/firmware/experiment/fuzz_experiment_shard.cpp LIBS marca::experiment)
endif()
