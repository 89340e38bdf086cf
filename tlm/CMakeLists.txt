# Reusable TLM infrastructure (namespace vp): no GrUG knowledge here.
add_library(grug_tlm STATIC
  config.cpp
  device.cpp
  initiator.cpp
  log.cpp
  memory.cpp
  output_file.cpp
  simulate.cpp
  register.cpp
  register_array.cpp
  register_bank.cpp
  register_log.cpp
  reservation.cpp
  router.cpp
  rsp_packet.cpp
  rsp_server.cpp
  stats.cpp
  traffic_generator.cpp
  trace.cpp
)
target_include_directories(grug_tlm PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(grug_tlm
  PUBLIC SystemC::systemc fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE ZLIB::ZLIB $<BUILD_INTERFACE:grug_warnings>)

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

# The build's provenance (tlm/build_info.h): version, git commit and build type, generated at
# every build into a file that changes only when they do (cmake/GrugBuildInfo.cmake). A
# library of its own, so that a new commit recompiles one file and relinks only its users.
set(GRUG_BUILD_INFO_CPP ${PROJECT_BINARY_DIR}/generated/build_info_data.cpp)
add_custom_target(grug_build_info_gen
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${GRUG_BUILD_INFO_CPP}
          -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=$<CONFIG>
          -P ${PROJECT_SOURCE_DIR}/cmake/GrugBuildInfo.cmake
  BYPRODUCTS ${GRUG_BUILD_INFO_CPP}
  VERBATIM)
add_library(grug_build_info STATIC build_info.cpp ${GRUG_BUILD_INFO_CPP})
add_dependencies(grug_build_info grug_build_info_gen)
target_include_directories(grug_build_info PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(grug_build_info PUBLIC nlohmann_json::nlohmann_json PRIVATE grug_warnings)
