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

# grug_isa_random_bodies(VAR): the random instruction bodies of the ISA differential test
# (tests/gen_isa_random.py), generated in the calling directory; VAR names the file.
# tools/isa_sweep.sh builds other seeds and F-vector salts in a folder of its own.
set(GRUG_ISA_RANDOM_SEED 1 CACHE STRING "Seed of the random instruction bodies")
set(GRUG_FPV_SALT "" CACHE STRING "FPV_SALT of the F and M vectors (empty: fp_vectors.h's)")
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(GRUG_ISA_RANDOM_GEN ${CMAKE_CURRENT_SOURCE_DIR}/tests/gen_isa_random.py)
function(grug_isa_random_bodies var)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/isa_random_bodies.S)
  add_custom_command(OUTPUT ${out}
    COMMAND Python3::Interpreter ${GRUG_ISA_RANDOM_GEN} ${GRUG_ISA_RANDOM_SEED} ${out}
    DEPENDS ${GRUG_ISA_RANDOM_GEN}
    COMMENT "Generating the random instruction bodies (seed ${GRUG_ISA_RANDOM_SEED})")
  set(${var} ${out} PARENT_SCOPE)
endfunction()
# The bodies' section at one address in every image that runs them, so that auipc and the
# links of jal and jalr give the same values under QEMU, on the host core and on SIMT lanes.
set(GRUG_ISA_RANDOM_LINK "-Wl,--section-start=.isa_random=0x80100000")
# grug_fp_vectors_salt(TARGET): builds TARGET's F and M vectors with GRUG_FPV_SALT, if set.
function(grug_fp_vectors_salt target)
  if(NOT GRUG_FPV_SALT STREQUAL "")
    target_compile_definitions(${target} PRIVATE FPV_SALT=${GRUG_FPV_SALT})
  endif()
endfunction()

add_subdirectory(drivers)
add_subdirectory(tests)
add_subdirectory(simt)
add_subdirectory(frame)
