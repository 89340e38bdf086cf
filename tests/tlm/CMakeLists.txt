grug_add_gtest(test_log SOURCES test_log.cpp LIBS grug_tlm)
