grug_add_gtest(test_cpu_isa SOURCES test_isa.cpp test_fpu.cpp test_exec.cpp LIBS grug_cpu)
grug_add_gtest(test_cpu_elf SOURCES test_elf.cpp LIBS grug_cpu)
grug_add_gtest(test_host_core SOURCES test_host_core.cpp LIBS grug_platform SYSTEMC)
grug_add_gtest(test_grug_driver SOURCES test_grug_driver.cpp LIBS grug_platform SYSTEMC)
grug_add_gtest(test_fp_reference SOURCES test_fp_reference.cpp
               LIBS grug_platform grug_test_fp_reference SYSTEMC)
# The ELF tests read the firmware's test programs.
if(TARGET firmware)
  add_dependencies(test_cpu_elf firmware)
  add_dependencies(test_host_core firmware)
  add_dependencies(test_grug_driver firmware)
  add_dependencies(test_fp_reference firmware)
endif()
# `grugsim elf`: exit status is the program's, and a fault prints its report.
add_test(NAME grugsim_elf.exit_code
         COMMAND grugsim elf ${PROJECT_BINARY_DIR}/firmware/tests/test_rv32im.elf)
add_test(NAME grugsim_elf.fault_report
         COMMAND grugsim elf ${PROJECT_BINARY_DIR}/firmware/tests/fault_illegal.elf)
set_tests_properties(grugsim_elf.fault_report PROPERTIES PASS_REGULAR_EXPRESSION
  "host hart 0: illegal instruction at 0x[0-9a-f]+ \\(write_hartid\\+0x4\\): 0xf1401073 csrrw zero, mhartid, zero")
add_test(NAME grugsim_elf.runaway
         COMMAND grugsim elf --max-instructions 1000 ${PROJECT_BINARY_DIR}/firmware/tests/fault_runaway.elf)
set_tests_properties(grugsim_elf.runaway PROPERTIES PASS_REGULAR_EXPRESSION
  "instruction limit reached.*runaway: 1000 instructions")
# --trace: one line per retired instruction, up to the limit.
set(GRUG_ELF_TRACE ${CMAKE_CURRENT_BINARY_DIR}/elf_trace.txt)
add_test(NAME grugsim_elf.trace
         COMMAND sh -c "rm -f '${GRUG_ELF_TRACE}'; '$<TARGET_FILE:grugsim>' elf --trace '${GRUG_ELF_TRACE}' --max-instructions 1000 '${PROJECT_BINARY_DIR}/firmware/tests/fault_runaway.elf'; test $? -eq 255 && test $(grep -c '^ *[0-9]* 0x[0-9a-f]\\{8\\} (0x[0-9a-f]\\{8\\}) ' '${GRUG_ELF_TRACE}') -eq 1000 && grep -q '^    1000 ' '${GRUG_ELF_TRACE}' && tail -n 1 '${GRUG_ELF_TRACE}' | grep -q '^# instruction limit reached at 0x[0-9a-f]\\{8\\}: the run stops$'")
set_tests_properties(grugsim_elf.exit_code grugsim_elf.fault_report grugsim_elf.runaway
                     grugsim_elf.trace PROPERTIES LABELS quick ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
