grug_add_gtest(test_log SOURCES test_log.cpp LIBS grug_tlm)
grug_add_gtest(test_config SOURCES test_config.cpp LIBS grug_tlm)
grug_add_gtest(test_stats SOURCES test_stats.cpp LIBS grug_tlm)
grug_add_gtest(test_register_bank SOURCES test_register_bank.cpp LIBS grug_tlm SYSTEMC)
grug_add_gtest(test_generated_registers SOURCES test_generated_registers.cpp LIBS grug_tlm SYSTEMC)
# The SystemRDL -> C++ exporter (tools/rdl/export_cpp.py), with the venv that tools/setup.sh makes.
if(EXISTS ${PROJECT_SOURCE_DIR}/.venv/bin/python)
  add_test(NAME test_export_cpp
    COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${PROJECT_SOURCE_DIR}/tools/rdl/test_export_cpp.py)
  set_tests_properties(test_export_cpp PROPERTIES LABELS quick)
endif()
