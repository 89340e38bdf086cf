# Reusable TLM infrastructure (namespace vp): no GrUG knowledge here.
add_library(grug_tlm STATIC
  config.cpp
  log.cpp
  memory.cpp
  output_file.cpp
  simulate.cpp
  register.cpp
  register_array.cpp
  register_bank.cpp
  reservation.cpp
  router.cpp
  stats.cpp
  trace.cpp
)
target_include_directories(grug_tlm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(grug_tlm
  PUBLIC SystemC::systemc fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE grug_warnings)

# libFuzzer targets (fuzz preset): the register bank over every generated register table,
# and the config parser.
if(GRUG_BUILD_FUZZERS)
  grug_add_fuzzer(fuzz_register_bank
    SOURCES fuzz/fuzz_register_bank.cpp register_bank.cpp register.cpp register_array.cpp log.cpp
    LIBS SystemC::systemc fmt::fmt
    CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/register_bank)
  grug_add_fuzzer(fuzz_config
    SOURCES fuzz/fuzz_config.cpp config.cpp
    LIBS fmt::fmt nlohmann_json::nlohmann_json
    CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/config)
endif()
