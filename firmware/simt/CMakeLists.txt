# SIMT kernel images (tests/simt runs them on the cluster): the SIMT crt0, the kernel linker
# script at 0x80000000, the kernels' SIMT_KERNEL entries.
set(GRUG_SIMT_LD ${CMAKE_CURRENT_SOURCE_DIR}/link.ld)

# grug_simt_kernel(NAME SOURCES...): a kernel image linked with the SIMT runtime.
function(grug_simt_kernel name)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/crt0.S ${ARGN})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${GRUG_SIMT_LD})
  target_link_libraries(${name} PRIVATE m)
  # Results are compared bit-exactly with the same C built for the host: no implicit FMA.
  target_compile_options(${name} PRIVATE -ffp-contract=off)
  target_link_options(${name} PRIVATE -T ${GRUG_SIMT_LD} -Wl,--no-warn-rwx-segments)
endfunction()

grug_simt_kernel(simt_test_kernels test_kernels.c)
grug_simt_kernel(simt_bench_kernels bench_kernels.c)
grug_simt_kernel(simt_patch_kernel patch_kernel.c)
grug_simt_kernel(simt_rejoin_kernel rejoin_kernel.c)
# The instruction tests of firmware/tests on SIMT lanes (tests/simt/test_simt_isa.cpp).
grug_simt_kernel(simt_isa_rv32im isa_tests.c ${CMAKE_CURRENT_SOURCE_DIR}/../tests/rv32im.S)
grug_simt_kernel(simt_isa_fp isa_tests.c ${CMAKE_CURRENT_SOURCE_DIR}/../tests/fp.c)
# The F and M differential vectors on SIMT lanes (tests/simt/test_simt_fp_reference.cpp).
grug_simt_kernel(simt_fp_vectors fp_vectors_kernel.c ${CMAKE_CURRENT_SOURCE_DIR}/../tests/fp_vectors.c)
grug_fp_vectors_salt(simt_fp_vectors)
# The random instruction bodies on SIMT lanes (tests/simt/test_simt_isa_random.cpp).
grug_isa_random_bodies(ISA_RANDOM_BODIES_S)
grug_simt_kernel(simt_isa_random isa_random_kernel.c
                 ${CMAKE_CURRENT_SOURCE_DIR}/../tests/isa_random.c ${ISA_RANDOM_BODIES_S})
target_link_options(simt_isa_random PRIVATE ${GRUG_ISA_RANDOM_LINK})
