# The firmware kit of an installed grugsim: find_package(grugsim CONFIG COMPONENTS firmware) in
# a project cross-compiled for the platform's RV32IMF host core (configured with
# --toolchain ${GRUGSIM_FIRMWARE_TOOLCHAIN}, languages C and ASM) defines, from the sources in
# ${GRUGSIM_FIRMWARE_DIR} (docs/drivers.md, "Out-of-tree drivers"):
#   grugsim::firmware_runtime   crt0 and runtime: start-up at 0x80000000, stdout on the UART,
#                               exit() through sim-control; include/ (platform_map.h, the
#                               generated register headers, ...) comes with it
#   grugsim::firmware_drivers   the GrUG, SIMT launch and interrupt-controller drivers
#   grugsim_firmware_program(NAME SOURCES...)   NAME.elf linked with the runtime and link.ld
# Leaves the targets undefined (and says why) when the project is not built for riscv32.
if(NOT CMAKE_SYSTEM_PROCESSOR STREQUAL "riscv32" OR NOT CMAKE_ASM_COMPILER_LOADED)
  message(WARNING "grugsim firmware: the project must be configured with --toolchain "
                  "${GRUGSIM_FIRMWARE_TOOLCHAIN} and enable the languages C and ASM")
  return()
endif()

set(GRUGSIM_FIRMWARE_LINKER_SCRIPT "${GRUGSIM_FIRMWARE_DIR}/runtime/link.ld")
if(NOT TARGET grugsim_firmware_runtime)
  # What firmware and models share: platform_map.h, the layouts, generated/*_regs.h.
  add_library(grugsim_firmware_headers INTERFACE)
  target_include_directories(grugsim_firmware_headers INTERFACE "${GRUGSIM_FIRMWARE_DIR}/include")
  target_compile_features(grugsim_firmware_headers INTERFACE c_std_11)

  add_library(grugsim_firmware_runtime OBJECT
    "${GRUGSIM_FIRMWARE_DIR}/runtime/crt0.S" "${GRUGSIM_FIRMWARE_DIR}/runtime/runtime.c")
  target_include_directories(grugsim_firmware_runtime PUBLIC "${GRUGSIM_FIRMWARE_DIR}/runtime")
  target_link_libraries(grugsim_firmware_runtime PUBLIC grugsim_firmware_headers)
  add_library(grugsim::firmware_runtime ALIAS grugsim_firmware_runtime)

  file(GLOB _grugsim_driver_sources "${GRUGSIM_FIRMWARE_DIR}/drivers/*.c")
  add_library(grugsim_firmware_drivers STATIC ${_grugsim_driver_sources})
  unset(_grugsim_driver_sources)
  target_include_directories(grugsim_firmware_drivers PUBLIC "${GRUGSIM_FIRMWARE_DIR}/drivers")
  target_link_libraries(grugsim_firmware_drivers PUBLIC grugsim_firmware_headers)
  add_library(grugsim::firmware_drivers ALIAS grugsim_firmware_drivers)
endif()

# grugsim_firmware_program(NAME SOURCES...): NAME.elf, linked at 0x80000000 with the runtime;
# `grugsim elf NAME.elf` runs it on the host core.
function(grugsim_firmware_program name)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf"
                        LINK_DEPENDS "${GRUGSIM_FIRMWARE_LINKER_SCRIPT}")
  target_link_libraries(${name} PRIVATE grugsim_firmware_runtime m)
  target_link_options(${name} PRIVATE -T "${GRUGSIM_FIRMWARE_LINKER_SCRIPT}"
                      -Wl,--no-warn-rwx-segments)
endfunction()
