# The host core (one RV32IMF hart on the bus) and a minimal memory-and-MMIO target for
# `grugsim elf` and the core's tests.
add_library(grug_host STATIC
  host_core.cpp
  elf_runner.cpp
  mini_soc.cpp
)
target_link_libraries(grug_host PUBLIC grug_cpu grug_tlm SystemC::systemc PRIVATE grug_warnings)
