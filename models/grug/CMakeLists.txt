# The GrUG unit (namespace grug): the TLM device over grug_core (models/grug_core/).
# grug_unit: the TLM device (registers, pipeline timing, cache misses over the bus).
add_library(grug_unit STATIC
  grug_unit.cpp
)
target_link_libraries(grug_unit PUBLIC grug_core grug_tlm PRIVATE $<BUILD_INTERFACE:grug_warnings>)
