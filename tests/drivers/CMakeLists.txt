# The C drivers (firmware/drivers/) run on the host core against the platform: the GrUG unit's
# (firmware/tests/test_grug_driver*.c) and the SIMT cluster's with the interrupt controller's
# (firmware/tests/test_simt_driver*.c); the driver headers are included to check their
# constants against the register map.
grug_add_gtest(test_grug_driver SOURCES test_grug_driver.cpp LIBS grug_platform SYSTEMC)
grug_add_gtest(test_simt_driver SOURCES test_simt_driver.cpp LIBS grug_platform SYSTEMC)
target_include_directories(test_simt_driver PRIVATE ${PROJECT_SOURCE_DIR}/firmware/include
                                                    ${PROJECT_SOURCE_DIR}/firmware/drivers)
if(TARGET firmware)
  add_dependencies(test_grug_driver firmware)
  add_dependencies(test_simt_driver firmware)
endif()

grug_apply_timeouts()
