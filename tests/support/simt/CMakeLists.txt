# The SIMT rigs that tests/simt and bench/bench_simt share, without gtest: the flat DMI memory
# (simt_test_memory.h), a cluster on it with a kernel image (cluster_rig.h) and the timed
# platform slice whose kernels are launched through registers (timed_rig.h), with the register
# initiator of tests/support/register_initiator.h.
add_library(grug_simt_rig STATIC timed_rig.cpp)
target_include_directories(grug_simt_rig PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(grug_simt_rig PUBLIC grug_simt PRIVATE fmt::fmt grug_warnings)
