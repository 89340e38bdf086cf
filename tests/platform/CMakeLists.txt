grug_add_gtest(test_sim_control SOURCES test_sim_control.cpp LIBS grug_platform_devices SYSTEMC)
grug_add_gtest(test_uart SOURCES test_uart.cpp LIBS grug_platform_devices SYSTEMC)
grug_add_gtest(test_irq_controller SOURCES test_irq_controller.cpp LIBS grug_platform_devices SYSTEMC)

grug_apply_timeouts()
