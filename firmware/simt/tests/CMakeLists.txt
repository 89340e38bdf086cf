# The test kernels of tests/simt (and tests/cli's `grugsim kernel` tests).
grug_simt_kernel(simt_test_kernels test_kernels.c)
grug_simt_kernel(simt_patch_kernel patch_kernel.c)
grug_simt_kernel(simt_rejoin_kernel rejoin_kernel.c)
# The instruction tests of firmware/isa on SIMT lanes (tests/simt/test_simt_isa.cpp).
grug_simt_kernel(simt_isa_rv32im isa_tests.c)
target_link_libraries(simt_isa_rv32im PRIVATE grug_isa_rv32im)
grug_simt_kernel(simt_isa_fp isa_tests.c)
target_link_libraries(simt_isa_fp PRIVATE grug_isa_fp)
# The F and M differential vectors on SIMT lanes (tests/simt/test_simt_fp_reference.cpp).
grug_simt_kernel(simt_fp_vectors fp_vectors_kernel.c)
target_link_libraries(simt_fp_vectors PRIVATE grug_isa_fp_vectors)
# The random instruction bodies on SIMT lanes (tests/simt/test_simt_isa_random.cpp).
grug_isa_random_bodies(ISA_RANDOM_BODIES_S)
grug_simt_kernel(simt_isa_random isa_random_kernel.c ${ISA_RANDOM_BODIES_S})
target_link_libraries(simt_isa_random PRIVATE grug_isa_random)
