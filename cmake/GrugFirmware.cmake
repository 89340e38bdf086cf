# The firmware is its own CMake project (firmware/) cross-built for RV32IMF through the
# toolchain file; it is an ExternalProject so that one `cmake --build` gives simulator
# and firmware. It is always built optimised and without the host's sanitizer flags.
include(ExternalProject)
find_program(GRUG_RISCV_GCC riscv64-unknown-elf-gcc REQUIRED)

set(GRUG_FIRMWARE_DIR ${PROJECT_BINARY_DIR}/firmware CACHE INTERNAL "Firmware build folder")
ExternalProject_Add(firmware
  SOURCE_DIR ${PROJECT_SOURCE_DIR}/firmware
  BINARY_DIR ${GRUG_FIRMWARE_DIR}
  CMAKE_ARGS
    -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/riscv32-toolchain.cmake
    -DCMAKE_BUILD_TYPE=Release
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  USES_TERMINAL_BUILD ON)
