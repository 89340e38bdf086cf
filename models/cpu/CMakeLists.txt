# The RV32IMF + Zicsr instruction-set model shared by the host core and every SIMT lane.
add_library(grug_cpu STATIC
  csr.cpp
  decode_cache.cpp
  elf_image.cpp
  fault_report.cpp
  fpu.cpp
  gdb_target.cpp
  isa.cpp
)
target_include_directories(grug_cpu PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(grug_cpu PUBLIC fmt::fmt PRIVATE PkgConfig::GRUG_LIBELF $<BUILD_INTERFACE:grug_warnings>)
# The FP slow path changes the host rounding mode: keep the compiler from folding or moving
# floating-point operations across it.
set_source_files_properties(fpu.cpp PROPERTIES COMPILE_OPTIONS "-frounding-math;-fno-math-errno")

# libFuzzer target for the ELF loader (fuzz preset); libelf itself is Debian's library.
if(GRUG_BUILD_FUZZERS)
  grug_add_fuzzer(fuzz_elf_image
    SOURCES fuzz/fuzz_elf_image.cpp elf_image.cpp
    LIBS PkgConfig::GRUG_LIBELF fmt::fmt
    CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/elf)
endif()
