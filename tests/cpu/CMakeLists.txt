grug_add_gtest(test_cpu_isa SOURCES test_isa.cpp test_fpu.cpp test_exec.cpp LIBS grug_cpu)
grug_add_gtest(test_cpu_elf SOURCES test_elf.cpp LIBS grug_cpu)
grug_add_gtest(test_qemu_reference SOURCES test_fp_reference.cpp test_isa_random.cpp
               LIBS grug_platform grug_test_reference SYSTEMC)
# The ELF tests read the firmware's test programs.
if(TARGET firmware)
  add_dependencies(test_cpu_elf firmware)
  add_dependencies(test_qemu_reference firmware)
endif()
# `grugsim elf`: exit status 0 for a program that exits with 0, 3 (incomplete) after a fault,
# which prints its report.
add_test(NAME grugsim_elf.exit_code
         COMMAND ${GRUG_EXPECT_RUN} 0 "grugsim: [0-9]+ instructions in [0-9.]+ s host time"
         $<TARGET_FILE:grugsim> elf ${PROJECT_BINARY_DIR}/firmware/tests/test_rv32im.elf)
add_test(NAME grugsim_elf.fault_report
         COMMAND ${GRUG_EXPECT_RUN} 3
         "host hart 0: illegal instruction at 0x[0-9a-f]+ \\(write_hartid\\+0x4\\): 0xf1401073 csrrw zero, mhartid, zero"
         $<TARGET_FILE:grugsim> elf ${PROJECT_BINARY_DIR}/firmware/tests/fault_illegal.elf)
add_test(NAME grugsim_elf.runaway
         COMMAND ${GRUG_EXPECT_RUN} 3 "instruction limit reached.*runaway: 1000 instructions"
         $<TARGET_FILE:grugsim> elf --max-instructions 1000
         ${PROJECT_BINARY_DIR}/firmware/tests/fault_runaway.elf)
# The files grugsim elf writes and an ELF it refuses, checked by tests/cpu/elf_test.py.
set(GRUG_ELF_TEST /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/elf_test.py)
# --trace: one line per retired instruction, up to the limit.
add_test(NAME grugsim_elf.trace
         COMMAND ${GRUG_EXPECT_RUN} 0 "elf_test: passed"
         ${GRUG_ELF_TEST} trace $<TARGET_FILE:grugsim>
         ${PROJECT_BINARY_DIR}/firmware/tests/fault_runaway.elf
         ${CMAKE_CURRENT_BINARY_DIR}/elf_trace.txt)
# --dump with a symbol: the host core's differential-vector records equal QEMU's, byte for
# byte (tests/cpu/test_fp_reference.cpp compares them record by record and names a mismatch).
add_test(NAME grugsim_elf.dump
         COMMAND ${GRUG_EXPECT_RUN} 0 "elf_test: passed"
         ${GRUG_ELF_TEST} dump $<TARGET_FILE:grugsim>
         ${PROJECT_BINARY_DIR}/firmware/tests/fp_vectors_host.elf
         ${PROJECT_BINARY_DIR}/firmware/tests/fp_vectors_linux.elf ${CMAKE_CURRENT_BINARY_DIR})
# A fault stops the run, and the dump is still written.
add_test(NAME grugsim_elf.dump_after_fault
         COMMAND ${GRUG_EXPECT_RUN} 0 "elf_test: passed"
         ${GRUG_ELF_TEST} dump_after_fault $<TARGET_FILE:grugsim>
         ${PROJECT_BINARY_DIR}/firmware/tests/fault_load.elf
         ${CMAKE_CURRENT_BINARY_DIR}/fault_load_main.bin)
# A dump of an unknown symbol, and one outside global memory, are refused before the run.
add_test(NAME grugsim_elf.dump_unknown_symbol
         COMMAND ${GRUG_EXPECT_RUN} 2
         "--dump nosuch:4=x.bin: ADDR 'nosuch': not a number and no such symbol in .*test_hello.elf"
         $<TARGET_FILE:grugsim> elf --dump nosuch:4=x.bin
         ${PROJECT_BINARY_DIR}/firmware/tests/test_hello.elf)
add_test(NAME grugsim_elf.dump_outside_memory
         COMMAND ${GRUG_EXPECT_RUN} 2
         "--dump: memory dump \\[0x1000, 0x1004\\) of .*test_hello.elf is not inside global memory \\[0x80000000, 0x[0-9a-f]+\\)"
         $<TARGET_FILE:grugsim> elf --dump 0x1000:4=x.bin
         ${PROJECT_BINARY_DIR}/firmware/tests/test_hello.elf)
# An output that cannot be written (/dev/full fails only when the stream is flushed) is an
# error naming it, and the program's exit code 0 becomes 1.
add_test(NAME grugsim_elf.stats_write_failure
         COMMAND ${GRUG_EXPECT_RUN} 1 "grugsim: error: --stats /dev/full: write failed"
         $<TARGET_FILE:grugsim> elf --stats /dev/full
         ${PROJECT_BINARY_DIR}/firmware/tests/test_rv32im.elf)
add_test(NAME grugsim_elf.dump_write_failure
         COMMAND ${GRUG_EXPECT_RUN} 1 "grugsim: error: --dump main:8=/dev/full: cannot write '/dev/full'"
         $<TARGET_FILE:grugsim> elf --dump main:8=/dev/full
         ${PROJECT_BINARY_DIR}/firmware/tests/test_rv32im.elf)
set_tests_properties(grugsim_elf.stats_write_failure grugsim_elf.dump_write_failure
                     PROPERTIES LABELS quick ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
set_tests_properties(grugsim_elf.exit_code grugsim_elf.fault_report grugsim_elf.runaway
                     grugsim_elf.trace grugsim_elf.dump grugsim_elf.dump_after_fault grugsim_elf.dump_unknown_symbol
                     grugsim_elf.dump_outside_memory PROPERTIES LABELS quick ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
# The reset sequence of a conformance suite (mtvec at the next instruction, CSRs an M-mode-only
# hart lacks, PMP WARL, no mret between the traps) runs to its tohost exit.
grug_cli_test(grugsim_elf.reset_csrs 0 "^reset sequence: 4 CSR writes trapped, PMP reads 0$"
              elf ${PROJECT_BINARY_DIR}/firmware/tests/test_reset_csrs.elf)
# Every exit path in every platform mode: the program's output and its exit code, reported with
# status 1, or passed through with --pass-exit-code.
foreach(mode functional timed)
  grug_cli_test(grugsim_elf.hello_${mode} 0 "^hello 42 grug 3.25$"
                elf --set platform.mode=${mode} ${PROJECT_BINARY_DIR}/firmware/tests/test_hello.elf)
  grug_cli_test(grugsim_elf.exit_tohost_${mode} 1
                "^grugsim elf: the program exited with code 3$"
                elf --set platform.mode=${mode} ${PROJECT_BINARY_DIR}/firmware/tests/test_exit_tohost.elf)
  grug_cli_test(grugsim_elf.exit_simctl_${mode} 1
                "^grugsim elf: the program exited with code 3$"
                elf --set platform.mode=${mode} ${PROJECT_BINARY_DIR}/firmware/tests/test_exit_simctl.elf)
  grug_cli_test(grugsim_elf.pass_exit_code_tohost_${mode} 3 "^exit 3 through tohost$"
                elf --pass-exit-code --set platform.mode=${mode}
                ${PROJECT_BINARY_DIR}/firmware/tests/test_exit_tohost.elf)
  grug_cli_test(grugsim_elf.pass_exit_code_simctl_${mode} 3 "^exit 3 through sim-control$"
                elf --pass-exit-code --set platform.mode=${mode}
                ${PROJECT_BINARY_DIR}/firmware/tests/test_exit_simctl.elf)
  grug_cli_test(grugsim_elf.rv32im_${mode} 0 "instructions in"
                elf --set platform.mode=${mode} ${PROJECT_BINARY_DIR}/firmware/tests/test_rv32im.elf)
endforeach()
# A copy of test_hello.elf cut inside its section header table is refused before the run,
# naming the file and the table (it used to load without symbols, miss tohost and spin).
add_test(NAME grugsim_elf.truncated_section_headers
  COMMAND ${GRUG_EXPECT_RUN} 0 "elf_test: passed"
          ${GRUG_ELF_TEST} truncated_section_headers $<TARGET_FILE:grugsim>
          ${PROJECT_BINARY_DIR}/firmware/tests/test_hello.elf ${CMAKE_CURRENT_BINARY_DIR}/hello_cut.elf)
set_tests_properties(grugsim_elf.truncated_section_headers PROPERTIES LABELS quick TIMEOUT 60
                     ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

grug_apply_timeouts()
