# The host core on the platform: programs, traps, interrupts, HTIF, DMI, the instruction trace.
grug_add_gtest(test_host_core SOURCES test_host_core.cpp LIBS grug_platform SYSTEMC)
if(TARGET firmware)
  add_dependencies(test_host_core firmware)
endif()

grug_apply_timeouts()
