# The project's instruction tests (firmware/isa): self-checking programs that exit 0, or the
# number of the first failing check. tests/cpu runs each on the host core.
grug_firmware_program(test_rv32im)
target_link_libraries(test_rv32im PRIVATE grug_isa_rv32im)
grug_firmware_program(test_fp)
target_link_libraries(test_fp PRIVATE grug_isa_fp)
grug_firmware_program(test_traps traps.c trap_vector.S)
grug_firmware_program(test_hello hello.c)
# The program the GDB stub test debugs (tests/cli/gdb_test.py), unoptimised for the debugger.
grug_firmware_program(test_gdb_target gdb_target.c)
target_compile_options(test_gdb_target PRIVATE -O0)
grug_firmware_program(test_interrupt interrupt.c trap_vector.S)
grug_firmware_program(test_reset_csrs reset_csrs.c trap_vector.S)
# A non-zero exit code through each exit path.
grug_firmware_program(test_exit_tohost exit_code.c)
target_compile_definitions(test_exit_tohost PRIVATE EXIT_TOHOST)
grug_firmware_program(test_exit_simctl exit_code.c)
grug_firmware_program(test_bus_errors bus_errors.c trap_vector.S)
# The F and M differential vectors (isa/fp_vectors.h): on the host core, and under QEMU's Linux
# user mode as the reference (no runtime: its own _start, Linux system calls for the output).
# grug_linux_user_program(NAME SOURCES...): such a reference program (linux_user.c's _start).
function(grug_linux_user_program name)
  add_executable(${name} linux_user.c ${ARGN})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${GRUG_RUNTIME_LD})
  target_link_options(${name} PRIVATE -T ${GRUG_RUNTIME_LD} -Wl,--no-warn-rwx-segments)
endfunction()
grug_firmware_program(fp_vectors_host fp_vectors_host.c)
grug_linux_user_program(fp_vectors_linux fp_vectors_linux.c)
target_link_libraries(fp_vectors_host PRIVATE grug_isa_fp_vectors)
target_link_libraries(fp_vectors_linux PRIVATE grug_isa_fp_vectors)
# The ISA differential test (isa/isa_random.h): random instruction bodies, the same two ways.
grug_isa_random_bodies(ISA_RANDOM_BODIES_S)
grug_firmware_program(isa_random_host isa_random_host.c ${ISA_RANDOM_BODIES_S})
grug_linux_user_program(isa_random_linux isa_random_linux.c ${ISA_RANDOM_BODIES_S})
target_link_libraries(isa_random_host PRIVATE grug_isa_random)
target_link_libraries(isa_random_linux PRIVATE grug_isa_random)
# Programs that must fault: tests/cpu checks the simulator's report.
grug_firmware_program(fault_illegal fault_illegal.c)
grug_firmware_program(fault_load fault_load.c)
grug_firmware_program(fault_runaway fault_runaway.c)
grug_firmware_program(fault_double fault_double.c)
# GrUG driver tests (firmware/drivers): the real unit through the host core, and a register
# block in RAM for the paths the unit cannot produce on demand.
grug_firmware_program(test_grug_driver test_grug_driver.c grug_irq_vector.S)
target_link_libraries(test_grug_driver PRIVATE grug_drivers)
grug_firmware_program(test_grug_driver_fake test_grug_driver_fake.c)
target_link_libraries(test_grug_driver_fake PRIVATE grug_drivers)
grug_firmware_program(test_grug_port test_grug_port.c)
# SIMT launch and interrupt-controller drivers: the host program and its kernels in one ELF on
# the real SIMT cluster, and a register block in RAM for what the cluster cannot produce.
grug_firmware_program(test_simt_driver test_simt_driver.c grug_irq_vector.S)
target_link_libraries(test_simt_driver PRIVATE grug_drivers)
grug_firmware_program(test_simt_driver_fake test_simt_driver_fake.c)
target_link_libraries(test_simt_driver_fake PRIVATE grug_drivers)
