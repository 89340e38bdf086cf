# SIMT kernel images (tests/simt and bench/bench_simt run them on the cluster). The SIMT
# runtime (runtime/): its crt0 and the kernel linker script at 0x80000000; the kernels' SIMT_KERNEL
# entries are in the images' own sources (tests/: the test kernels, bench/: the bench kernels).
set(GRUG_SIMT_CRT0 ${CMAKE_CURRENT_SOURCE_DIR}/runtime/crt0.S)
set(GRUG_SIMT_LD ${CMAKE_CURRENT_SOURCE_DIR}/runtime/link.ld)

# grug_simt_kernel(NAME SOURCES...): a kernel image linked with the SIMT runtime.
function(grug_simt_kernel name)
  add_executable(${name} ${GRUG_SIMT_CRT0} ${ARGN})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${GRUG_SIMT_LD})
  target_link_libraries(${name} PRIVATE m)
  # Results are compared bit-exactly with the same C built for the host: no implicit FMA.
  target_compile_options(${name} PRIVATE -ffp-contract=off)
  target_link_options(${name} PRIVATE -T ${GRUG_SIMT_LD} -Wl,--no-warn-rwx-segments)
endfunction()

add_subdirectory(tests)
add_subdirectory(bench)
