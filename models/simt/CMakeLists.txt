# The SIMT cluster: functional warps/cores/cluster, reconvergence analysis, lane memory path.
add_library(grug_simt STATIC
  core_timing.cpp
  grug_accel.cpp
  lane_memory.cpp
  post_dominators.cpp
  reconvergence_table.cpp
  run_translator.cpp
  run_translator_ops.cpp
  simt_cluster.cpp
  simt_cluster_timed.cpp
  simt_core.cpp
  simt_device.cpp
  simt_params.cpp
  warp.cpp
)
target_include_directories(grug_simt PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(grug_simt PUBLIC grug_cpu grug_core grug_tlm SystemC::systemc fmt::fmt PRIVATE $<BUILD_INTERFACE:grug_warnings>)
