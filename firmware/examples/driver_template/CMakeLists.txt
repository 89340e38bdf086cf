# An out-of-tree driver for the grugsim platform's host core, built against an installed grugsim
# (docs/drivers.md, "Out-of-tree drivers"): copy this folder, put your C files in, then
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<prefix> \
#         --toolchain <prefix>/share/grugsim/firmware/riscv32-toolchain.cmake
#   cmake --build build && <prefix>/bin/grugsim elf build/driver.elf
# The toolchain file selects Debian's riscv64-unknown-elf-gcc with -march=rv32imf -mabi=ilp32f
# and picolibc; the package's firmware component gives the runtime (crt0, link.ld at
# 0x80000000, UART stdout, exit through sim-control), the shared and generated register
# headers and the GrUG, SIMT and interrupt-controller drivers.
cmake_minimum_required(VERSION 3.25)
project(grug_driver_template LANGUAGES C ASM)

find_package(grugsim 0.1 CONFIG REQUIRED COMPONENTS firmware)

add_compile_options(-O2 -Wall -Wextra -Werror)
grugsim_firmware_program(driver driver.c)
target_link_libraries(driver PRIVATE grugsim::firmware_drivers)
