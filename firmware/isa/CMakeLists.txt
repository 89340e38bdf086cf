# The ISA test bodies that the host core's tests (tests/) and the SIMT lanes (simt/tests/) both
# run, each program with its own front end: an INTERFACE library per body, whose sources (and
# headers, flags) go into every program that links it.
add_library(grug_isa_rv32im INTERFACE)
target_sources(grug_isa_rv32im INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/rv32im.S)
add_library(grug_isa_fp INTERFACE)
target_sources(grug_isa_fp INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/fp.c)

# The F and M differential vectors (fp_vectors.h), built with GRUG_FPV_SALT if set.
set(GRUG_FPV_SALT "" CACHE STRING "FPV_SALT of the F and M vectors (empty: fp_vectors.h's)")
add_library(grug_isa_fp_vectors INTERFACE)
target_sources(grug_isa_fp_vectors INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/fp_vectors.c)
target_include_directories(grug_isa_fp_vectors INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
if(NOT GRUG_FPV_SALT STREQUAL "")
  target_compile_definitions(grug_isa_fp_vectors INTERFACE FPV_SALT=${GRUG_FPV_SALT})
endif()

# The ISA differential test (isa_random.h). Its bodies' section is at one address in every
# image that runs them, so that auipc and the links of jal and jalr give the same values under
# QEMU, on the host core and on SIMT lanes.
add_library(grug_isa_random INTERFACE)
target_sources(grug_isa_random INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/isa_random.c)
target_include_directories(grug_isa_random INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_options(grug_isa_random INTERFACE "-Wl,--section-start=.isa_random=0x80100000")

# grug_isa_random_bodies(VAR): the random instruction bodies of the ISA differential test
# (gen_isa_random.py), generated in the calling directory; VAR names the file. A program that
# links grug_isa_random lists it among its sources. tools/isa_sweep.sh builds other seeds and
# F-vector salts in a folder of its own.
set(GRUG_ISA_RANDOM_SEED 1 CACHE STRING "Seed of the random instruction bodies")
function(grug_isa_random_bodies var)
  set(gen ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/gen_isa_random.py)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/isa_random_bodies.S)
  add_custom_command(OUTPUT ${out}
    COMMAND Python3::Interpreter ${gen} ${GRUG_ISA_RANDOM_SEED} ${out}
    DEPENDS ${gen}
    COMMENT "Generating the random instruction bodies (seed ${GRUG_ISA_RANDOM_SEED})")
  set(${var} ${out} PARENT_SCOPE)
endfunction()
