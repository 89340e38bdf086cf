# The GrUG unit (namespace grug).
# grug_core: the functional core without SystemC -- hash and projection stages, hash-table
# cache, ISA decode -- for the device, the scene compiler's reference tracer and tests.
add_library(grug_core STATIC
  grug_hash.cpp
  grug_isa.cpp
  hash_cache.cpp
)
target_include_directories(grug_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(grug_core PRIVATE $<BUILD_INTERFACE:grug_warnings>)

# grug_unit: the TLM device (registers, pipeline timing, cache misses over the bus).
add_library(grug_unit STATIC
  grug_unit.cpp
)
target_link_libraries(grug_unit PUBLIC grug_core grug_tlm PRIVATE $<BUILD_INTERFACE:grug_warnings>)
