# Firmware for the platform's RV32IMF cores, cross-built through cmake/riscv32-toolchain.cmake.
cmake_minimum_required(VERSION 3.25)
project(grug_firmware LANGUAGES C ASM)

set(CMAKE_C_STANDARD 11)
# No FMA contraction: the native reference tracers compute the same per-ray arithmetic
# without it, bit for bit; fused operations are written explicitly (__builtin_fmaf).
add_compile_options(-O2 -g -ffp-contract=off -Wall -Wextra -Werror)
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/include)
# Debug info names the files relative to the firmware's source and build folders, so that an
# installed ELF (share/grugsim/firmware/frame/frame.elf) names no path of the build machine.
add_compile_options(-ffile-prefix-map=${CMAKE_SOURCE_DIR}=firmware
                    -ffile-prefix-map=${CMAKE_BINARY_DIR}=build/firmware
                    "$<$<COMPILE_LANGUAGE:ASM>:-Wa,--debug-prefix-map,${CMAKE_SOURCE_DIR}=firmware>"
                    "$<$<COMPILE_LANGUAGE:ASM>:-Wa,--debug-prefix-map,${CMAKE_BINARY_DIR}=build/firmware>")

# Bare-metal runtime: crt0, linker script at 0x80000000, UART stdout, exit, HTIF tohost.
add_library(grug_runtime OBJECT runtime/crt0.S runtime/runtime.c)
target_include_directories(grug_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
set(GRUG_RUNTIME_LD ${CMAKE_CURRENT_SOURCE_DIR}/runtime/link.ld)

# grug_firmware_program(NAME SOURCES...): an ELF linked at 0x80000000 with the runtime.
function(grug_firmware_program name)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${GRUG_RUNTIME_LD})
  target_link_libraries(${name} PRIVATE grug_runtime m)
  target_link_options(${name} PRIVATE -T ${GRUG_RUNTIME_LD} -Wl,--no-warn-rwx-segments)
endfunction()

# Python runs the ISA test's generator (isa/gen_isa_random.py) in the folders of its programs.
find_package(Python3 COMPONENTS Interpreter REQUIRED)

add_subdirectory(drivers)
add_subdirectory(isa)
add_subdirectory(tests)
add_subdirectory(simt)
add_subdirectory(frame)
