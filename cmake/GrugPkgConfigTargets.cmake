# SystemC 2.3.4 and libelf ship no CMake config: SystemC::systemc wraps pkg-config (systemc,
# tlm) and PkgConfig::GRUG_LIBELF wraps libelf. Debian built SystemC as C++17, which is this
# project's standard too: SC_CPLUSPLUS must match the library's, so it is part of the target.
# Included by GrugDependencies.cmake and by the installed package (grugsimConfig.cmake), so a
# consumer of grugsim::* compiles and links SystemC as the libraries did. Needs PkgConfig;
# leaves the targets undefined when a module is missing (the includer reports it).
pkg_check_modules(GRUG_SYSTEMC QUIET IMPORTED_TARGET systemc tlm)
if(GRUG_SYSTEMC_FOUND AND NOT TARGET SystemC::systemc)
  add_library(SystemC::systemc INTERFACE IMPORTED)
  target_link_libraries(SystemC::systemc INTERFACE PkgConfig::GRUG_SYSTEMC)
  target_compile_definitions(SystemC::systemc INTERFACE SC_CPLUSPLUS=201703L)
  target_compile_features(SystemC::systemc INTERFACE cxx_std_17)
endif()
pkg_check_modules(GRUG_LIBELF QUIET IMPORTED_TARGET libelf)
