# `cmake --install build/release --prefix P` (docs/package.md): the model libraries as the CMake
# package grugsim (find_package(grugsim CONFIG), targets grugsim::tlm, ::grug, ::host, ...), their
# headers under P/include/grugsim with the source tree's paths ("tlm/router.h",
# "models/grug/grug_unit.h", the generated register tables), the grugsim executable with its
# default scene, views and frame firmware, and the firmware kit (runtime, linker script, shared
# and generated headers, drivers, toolchain file) for out-of-tree drivers.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(GRUG_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/grugsim)
set(GRUG_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/grugsim)
set(GRUG_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/grugsim)

# Exported library -> name in the grugsim:: namespace. The interfaces need SystemC, fmt,
# nlohmann-json and (link only) libelf and zlib; the package config finds them again.
set(GRUG_EXPORTED_LIBRARIES
  grug_tlm tlm
  grug_core grug_core
  grug_unit grug
  grug_cpu cpu
  grug_host host
  grug_simt simt
  grug_platform_devices platform_devices
  grug_platform platform)
set(targets "")
while(GRUG_EXPORTED_LIBRARIES)
  list(POP_FRONT GRUG_EXPORTED_LIBRARIES target name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  add_library(grugsim::${name} ALIAS ${target})
  list(APPEND targets ${target})
endwhile()
install(TARGETS ${targets} EXPORT grugsimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${GRUG_INSTALL_INCLUDEDIR})
install(EXPORT grugsimTargets NAMESPACE grugsim:: DESTINATION ${GRUG_INSTALL_CMAKEDIR})

# Headers of the exported libraries, at their source-tree paths (the generated register
# tables are committed beside them; the models include the firmware's shared headers).
foreach(dir tlm models/cpu models/host models/grug_core models/grug models/simt models/platform
            firmware/include)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${GRUG_INSTALL_INCLUDEDIR}/${dir}
    FILES_MATCHING PATTERN "*.h" PATTERN "*.inc"
    PATTERN fuzz EXCLUDE)
endforeach()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/grugsimConfig.cmake.in
  ${PROJECT_BINARY_DIR}/grugsimConfig.cmake
  INSTALL_DESTINATION ${GRUG_INSTALL_CMAKEDIR}
  PATH_VARS GRUG_INSTALL_DATADIR CMAKE_INSTALL_BINDIR)
# 0.x: a minor version may change the interfaces. grugsimConfigVersion.cmake wraps the basic
# file so that RV32 cross builds find the firmware component.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/grugsimConfigVersionBasic.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/grugsimConfig.cmake
  ${PROJECT_SOURCE_DIR}/cmake/grugsimConfigVersion.cmake
  ${PROJECT_BINARY_DIR}/grugsimConfigVersionBasic.cmake
  ${PROJECT_SOURCE_DIR}/cmake/GrugPkgConfigTargets.cmake
  ${PROJECT_SOURCE_DIR}/cmake/grugsimFirmware.cmake
  DESTINATION ${GRUG_INSTALL_CMAKEDIR})

# The simulator: bin/grugsim finds its data in ../share/grugsim (models/cli/data_file.h).
install(TARGETS grugsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS grug_image_io LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/grugsim)
install(FILES ${PROJECT_SOURCE_DIR}/scenes/views.json DESTINATION ${GRUG_INSTALL_DATADIR}/scenes)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${GRUG_INSTALL_DATADIR}/scenes
  FILES_MATCHING PATTERN "*.glb" PATTERN fuzz EXCLUDE)

# The firmware kit (share/grugsim/firmware): sources, not objects, so that a driver project
# builds them with its own flags; grugsimFirmware.cmake defines the targets.
set(fw ${GRUG_INSTALL_DATADIR}/firmware)
install(FILES ${PROJECT_SOURCE_DIR}/cmake/riscv32-toolchain.cmake DESTINATION ${fw})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/firmware/include/ DESTINATION ${fw}/include
  FILES_MATCHING PATTERN "*.h")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/firmware/runtime/ DESTINATION ${fw}/runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/firmware/drivers/ DESTINATION ${fw}/drivers
  FILES_MATCHING PATTERN "*.c" PATTERN "*.h")
if(GRUG_BUILD_FIRMWARE)
  install(FILES ${GRUG_FIRMWARE_DIR}/frame/frame.elf DESTINATION ${fw}/frame)
endif()
