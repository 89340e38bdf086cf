# grug_core (namespace grug): the GrUG arithmetic without SystemC -- the hash and projection
# stages, the hash-table cache, the instruction decode -- below both the unit (models/grug/)
# and the scene compiler's reference tracer (scenes/), which use the very same functions.
add_library(grug_core STATIC
  grug_hash.cpp
  grug_isa.cpp
  hash_cache.cpp
)
target_include_directories(grug_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(grug_core PRIVATE $<BUILD_INTERFACE:grug_warnings>)
