# Benchmarks (not tests): each prints its figures.
add_executable(bench_registers bench_registers.cpp)
target_link_libraries(bench_registers PRIVATE grug_tlm SystemC::systemc fmt::fmt grug_warnings)
add_executable(bench_memory bench_memory.cpp)
target_link_libraries(bench_memory PRIVATE grug_tlm SystemC::systemc fmt::fmt grug_warnings)
add_executable(bench_grug bench_grug.cpp)
target_link_libraries(bench_grug PRIVATE grug_unit SystemC::systemc fmt::fmt grug_warnings)
