# Device drivers for the host program and the driver tests (docs/drivers.md).
add_library(grug_drivers STATIC grug_driver.c irq_driver.c simt_driver.c)
target_include_directories(grug_drivers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
