# The host core: one RV32IMF hart on the bus (the platform wires it).
add_library(grug_host STATIC
  gdb_stub.cpp
  host_core.cpp
  host_core_debug.cpp
  host_core_trace.cpp
)
target_link_libraries(grug_host PUBLIC grug_cpu grug_core grug_tlm SystemC::systemc PRIVATE $<BUILD_INTERFACE:grug_warnings>)
