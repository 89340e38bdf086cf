grug_add_gtest(test_sim_control SOURCES test_sim_control.cpp LIBS grug_platform_devices SYSTEMC)
grug_add_gtest(test_uart SOURCES test_uart.cpp LIBS grug_platform_devices SYSTEMC)
grug_add_gtest(test_irq_controller SOURCES test_irq_controller.cpp LIBS grug_platform_devices SYSTEMC)
# The SIMT and interrupt-controller drivers on the platform (firmware/tests/test_simt_driver*.c);
# the C driver header is included to check its fault causes against the register map.
grug_add_gtest(test_simt_driver SOURCES test_simt_driver.cpp LIBS grug_platform SYSTEMC)
target_include_directories(test_simt_driver PRIVATE ${PROJECT_SOURCE_DIR}/firmware/include
                                                    ${PROJECT_SOURCE_DIR}/firmware/drivers)
if(TARGET firmware)
  add_dependencies(test_simt_driver firmware)
endif()

grug_apply_timeouts()
