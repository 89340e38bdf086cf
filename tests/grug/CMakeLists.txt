# The GrUG unit as a TLM device (the arithmetic it shares with the scene compiler: tests/grug_core).
grug_add_gtest(test_grug_unit SOURCES test_grug_unit.cpp LIBS grug_unit SYSTEMC)

grug_apply_timeouts()
