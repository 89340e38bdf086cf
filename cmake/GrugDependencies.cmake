# Every dependency comes from Debian's packages: find_package where a config exists,
# pkg-config where it does not. Nothing is vendored.
find_package(PkgConfig REQUIRED)

# SystemC 2.3.4 ships no CMake config; wrap pkg-config in SystemC::systemc.
# Debian built it as C++17, which is this project's standard too (SC_CPLUSPLUS must match).
pkg_check_modules(GRUG_SYSTEMC REQUIRED IMPORTED_TARGET systemc tlm)
if(NOT TARGET SystemC::systemc)
  add_library(SystemC::systemc INTERFACE IMPORTED)
  target_link_libraries(SystemC::systemc INTERFACE PkgConfig::GRUG_SYSTEMC)
  target_compile_definitions(SystemC::systemc INTERFACE SC_CPLUSPLUS=201703L)
endif()

find_package(embree 3 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

# OpenImageIO's CMake config needs extra packages; pkg-config does not.
pkg_check_modules(GRUG_OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(GRUG_LIBELF REQUIRED IMPORTED_TARGET libelf)

if(GRUG_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(GRUG_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
