# The GrUG unit from an installed grugsim package (docs/package.md): its own sc_main, a TLM
# initiator of its own on the router, and global memory behind it.
#   cmake -S examples/grug_unit -B build/grug_unit -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build/grug_unit && build/grug_unit/grug_unit_example
cmake_minimum_required(VERSION 3.25)
project(grug_unit_example LANGUAGES CXX)

find_package(grugsim 0.1 CONFIG REQUIRED)

add_executable(grug_unit_example grug_unit_example.cpp)
# grugsim::grug is the unit (with grugsim::tlm: router, memory, registers); SystemC comes along,
# with the C++17 and SC_CPLUSPLUS it was built with.
target_link_libraries(grug_unit_example PRIVATE grugsim::grug)
target_compile_options(grug_unit_example PRIVATE -Wall -Wextra -Werror)
