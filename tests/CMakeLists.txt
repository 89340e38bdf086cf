# Test suite. Labels: quick (unit and model tests, well under a minute in all),
# full (exhaustive, minutes), perf (timing-sensitive; never run by CI).
# gtest_discover_tests makes every TEST its own ctest entry, so each runs in its own
# process: a SystemC simulation can be elaborated only once per process.

add_library(grug_test_sc_main STATIC support/gtest_sc_main.cpp)
target_link_libraries(grug_test_sc_main PUBLIC GTest::gtest SystemC::systemc PRIVATE grug_warnings)
# The QEMU references of the ISA tests (tests/cpu, tests/simt): the F and M differential
# vectors and the random instruction bodies.
add_library(grug_test_reference STATIC
  support/qemu.cpp support/fp_reference.cpp support/isa_random_reference.cpp)
target_link_libraries(grug_test_reference PUBLIC fmt::fmt PRIVATE grug_warnings)
target_include_directories(grug_test_reference PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(grug_test_reference PRIVATE GRUG_BINARY_DIR="${PROJECT_BINARY_DIR}")

# Timeouts. Every test has its own TIMEOUT, a few times what it takes in a release build on an
# idle 2-core machine (a unit test well under a second: 30 s; a command-line test: 60 s;
# slower ones name theirs), multiplied by GRUG_TIMEOUT_SCALE for the slower builds (debug and
# sanitizers). A hung test then fails in seconds to minutes, not at the preset's 300 s.
if(GRUG_SANITIZE)
  set(GRUG_TIMEOUT_SCALE 8)
elseif(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set(GRUG_TIMEOUT_SCALE 6)
else()
  set(GRUG_TIMEOUT_SCALE 1)
endif()

# grug_add_gtest(NAME SOURCES src... [LIBS lib...] [LABELS label...] [TIMEOUT seconds] [SYSTEMC])
# SYSTEMC marks a test that elaborates a simulation (documentation; every test runs alone).
# TIMEOUT: per TEST at release speed (default 30; 3600 for the full label's exhaustive tests).
function(grug_add_gtest name)
  cmake_parse_arguments(ARG "SYSTEMC" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  # Every test gets the sc_main entry, SystemC or not: project libraries pull in libsystemc
  # (which needs an sc_main) as soon as any object of theirs uses it, e.g. under sanitizers.
  target_link_libraries(${name} PRIVATE grug_test_sc_main)
  target_link_libraries(${name} PRIVATE GTest::gmock ${ARG_LIBS} grug_warnings)
  target_compile_definitions(${name} PRIVATE
    GRUG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GRUG_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_LABELS)
    set(ARG_LABELS quick)
  endif()
  if(NOT ARG_TIMEOUT)
    if("full" IN_LIST ARG_LABELS)
      set(ARG_TIMEOUT 3600)
    else()
      set(ARG_TIMEOUT 30)
    endif()
  endif()
  math(EXPR timeout "${ARG_TIMEOUT} * ${GRUG_TIMEOUT_SCALE}")
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${timeout}
               ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
endfunction()

# ${GRUG_EXPECT_RUN} STATUS REGEX COMMAND...: a command-line test that checks both the exit
# status and the combined output (PASS_REGULAR_EXPRESSION alone ignores the exit status).
set(GRUG_EXPECT_RUN sh ${CMAKE_CURRENT_SOURCE_DIR}/support/expect_run.sh)

# grug_cli_test(NAME STATUS PATTERN ARG...): `grugsim ARG...` must exit with STATUS and print
# (stdout or stderr) a line matching the regular expression PATTERN (Perl syntax, "." stays in
# its line). The same check as ${GRUG_EXPECT_RUN}, for the common case of one grugsim command.
function(grug_cli_test name status pattern)
  add_test(NAME ${name}
    COMMAND ${GRUG_EXPECT_RUN} ${status} "(?m-s)(?:${pattern})" $<TARGET_FILE:grugsim> ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS quick
                       ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
endfunction()

# grug_apply_timeouts(): the last call of each tests/ folder's CMakeLists.txt. The tests
# add_test made there (the gtest ones have theirs) get 60 s unless they named their own, all
# scaled for the build.
function(grug_apply_timeouts)
  get_property(tests DIRECTORY PROPERTY TESTS)
  foreach(t IN LISTS tests)
    get_test_property(${t} TIMEOUT seconds)
    if(NOT seconds)
      set(seconds 60)
    endif()
    math(EXPR seconds "${seconds} * ${GRUG_TIMEOUT_SCALE}")
    set_tests_properties(${t} PROPERTIES TIMEOUT ${seconds})
  endforeach()
endfunction()

add_subdirectory(tlm)
add_subdirectory(cpu)
add_subdirectory(host)
add_subdirectory(grug_core)
add_subdirectory(grug)
add_subdirectory(scene)
add_subdirectory(platform)
add_subdirectory(drivers)
add_subdirectory(simt)
add_subdirectory(cli)
add_subdirectory(frame)
add_subdirectory(package)
