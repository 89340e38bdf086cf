# Platform devices (namespace platform): simulation control, console UART and the host core's
# interrupt controller, each built from its generated register table.
add_library(grug_platform_devices STATIC
  irq_controller.cpp
  sim_control.cpp
  uart.cpp
)
target_include_directories(grug_platform_devices PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(grug_platform_devices PUBLIC grug_tlm SystemC::systemc PRIVATE $<BUILD_INTERFACE:grug_warnings>)

# The platform: instantiates and wires the blocks, owns the memory map; the bare-ELF run
# (elf_run) and the SIMT kernel launcher (kernel_launcher) use it.
add_library(grug_platform STATIC
  platform.cpp
  elf_run.cpp
  simt_gdb_threads.cpp
  kernel_launcher.cpp
)
target_link_libraries(grug_platform
  PUBLIC grug_platform_devices grug_host grug_unit grug_simt grug_tlm SystemC::systemc
  PRIVATE $<BUILD_INTERFACE:grug_warnings>)
