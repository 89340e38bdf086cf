# Benchmarks (not tests): each prints its figures.
add_executable(bench_registers bench_registers.cpp)
target_link_libraries(bench_registers PRIVATE grug_tlm SystemC::systemc fmt::fmt grug_warnings)
add_executable(bench_memory bench_memory.cpp)
target_link_libraries(bench_memory PRIVATE grug_tlm SystemC::systemc fmt::fmt grug_warnings)
add_executable(bench_grug bench_grug.cpp)
target_link_libraries(bench_grug PRIVATE grug_unit SystemC::systemc fmt::fmt grug_warnings)
# Host-core MIPS on the shared ray-traversal-like benchmark (built from ../shared/bench when
# that folder is beside the repository).
add_executable(bench_cpu bench_cpu.cpp)
target_link_libraries(bench_cpu PRIVATE grug_platform SystemC::systemc fmt::fmt grug_warnings)
set(GRUG_SHARED_BENCH_SRC ${PROJECT_SOURCE_DIR}/../shared/bench)
if(EXISTS ${GRUG_SHARED_BENCH_SRC}/Makefile)
  set(GRUG_SHARED_BENCH_OUT ${CMAKE_CURRENT_BINARY_DIR}/shared_bench)
  file(GLOB GRUG_SHARED_BENCH_SOURCES ${GRUG_SHARED_BENCH_SRC}/*.c ${GRUG_SHARED_BENCH_SRC}/*.h
       ${GRUG_SHARED_BENCH_SRC}/*.S ${GRUG_SHARED_BENCH_SRC}/*.in)
  add_custom_command(
    OUTPUT ${GRUG_SHARED_BENCH_OUT}/bench_check.elf ${GRUG_SHARED_BENCH_OUT}/bench_native
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GRUG_SHARED_BENCH_OUT}
    COMMAND make -s -C ${GRUG_SHARED_BENCH_SRC} OUT=${GRUG_SHARED_BENCH_OUT}
    DEPENDS ${GRUG_SHARED_BENCH_SOURCES}
    COMMENT "Building the shared host-core benchmark")
  add_custom_target(shared_bench DEPENDS ${GRUG_SHARED_BENCH_OUT}/bench_check.elf
                                         ${GRUG_SHARED_BENCH_OUT}/bench_native)
  add_dependencies(bench_cpu shared_bench)
  target_compile_definitions(bench_cpu PRIVATE GRUG_SHARED_BENCH_DIR="${GRUG_SHARED_BENCH_OUT}")
endif()
add_executable(bench_scene bench_scene.cpp)
target_link_libraries(bench_scene PRIVATE grug_scene fmt::fmt grug_warnings)
target_compile_definitions(bench_scene PRIVATE GRUG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               GRUG_SHARED_SCENES_DIR="${PROJECT_SOURCE_DIR}/../shared/scenes")
add_executable(bench_simt bench_simt.cpp)
target_link_libraries(bench_simt PRIVATE grug_simt_rig fmt::fmt grug_warnings)
target_compile_definitions(bench_simt PRIVATE GRUG_BINARY_DIR="${PROJECT_BINARY_DIR}")
if(TARGET firmware)
  add_dependencies(bench_simt firmware)
endif()
