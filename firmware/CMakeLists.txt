# Firmware for the platform's RV32IMF cores, cross-built through cmake/riscv32-toolchain.cmake.
cmake_minimum_required(VERSION 3.25)
project(grug_firmware LANGUAGES C ASM)

set(CMAKE_C_STANDARD 11)
add_compile_options(-O2 -g -Wall -Wextra -Werror)
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/include)
