# libFuzzer targets (GRUG_BUILD_FUZZERS, the `fuzz` preset: clang). The code under test is
# compiled into each target, not linked from the project libraries, so that it is
# instrumented (coverage, AddressSanitizer, UndefinedBehaviorSanitizer). grug_warnings is
# GCC-flavoured (-Wshadow=local), so the targets get their own warning flags.

set(GRUG_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

# Short run of every fuzzer over its seed corpus, label `full`.
set(GRUG_FUZZ_SMOKE_RUNS 20000 CACHE STRING "Executions of each fuzzer's ctest smoke run")

# grug_add_fuzzer(NAME SOURCES src... [LIBS lib...] [DEFINITIONS def...] CORPUS dir)
function(grug_add_fuzzer name)
  cmake_parse_arguments(ARG "" "CORPUS" "SOURCES;LIBS;DEFINITIONS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${GRUG_FUZZ_FLAGS} -Wall -Wextra -Werror)
  target_compile_definitions(${name} PRIVATE ${ARG_DEFINITIONS})
  target_link_options(${name} PRIVATE ${GRUG_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  # The seeds are read only: new inputs go to a scratch corpus in the build tree.
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus)
  add_test(NAME ${name}_smoke
    COMMAND $<TARGET_FILE:${name}> -runs=${GRUG_FUZZ_SMOKE_RUNS} -seed=1 -max_len=4096
            ${scratch} ${ARG_CORPUS})
  set_tests_properties(${name}_smoke PROPERTIES LABELS full TIMEOUT 600
    FIXTURES_REQUIRED ${name}_scratch)
  add_test(NAME ${name}_scratch_dir COMMAND ${CMAKE_COMMAND} -E make_directory ${scratch})
  set_tests_properties(${name}_scratch_dir PROPERTIES LABELS full FIXTURES_SETUP ${name}_scratch)
endfunction()
