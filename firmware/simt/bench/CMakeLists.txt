# The bench kernels of bench/bench_simt (k_rays).
grug_simt_kernel(simt_bench_kernels bench_kernels.c)
