# Every dependency comes from Debian's packages: find_package where a config exists,
# pkg-config where it does not. Nothing is vendored.
find_package(PkgConfig REQUIRED)

include(GrugPkgConfigTargets)
if(NOT TARGET SystemC::systemc)
  message(FATAL_ERROR "SystemC not found through pkg-config (modules systemc and tlm)")
endif()

find_package(embree 3 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
# zlib: gzip-compressed traces (trace.file ending in .gz).
find_package(ZLIB REQUIRED)

# OpenImageIO's CMake config needs extra packages; pkg-config does not.
pkg_check_modules(GRUG_OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
if(NOT GRUG_LIBELF_FOUND) # looked up by GrugPkgConfigTargets.cmake
  message(FATAL_ERROR "libelf not found through pkg-config")
endif()

if(GRUG_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(GRUG_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
