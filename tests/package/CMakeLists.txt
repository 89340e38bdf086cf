# The installed package (docs/package.md), end to end: `cmake --install` into a folder of the
# build tree, checked to name neither the build nor the source tree; the GrUG unit example and
# the out-of-tree driver template built against it; the installed grugsim running its default
# scene from share/grugsim. Not with sanitizers: a consumer would need their runtime too.
if(NOT GRUG_SANITIZE STREQUAL "" OR NOT GRUG_BUILD_FIRMWARE)
  return()
endif()
set(GRUG_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR})
set(GRUG_PREFIX ${GRUG_PACKAGE_DIR}/prefix)
# The consumers' configure arguments, and their test (tests/package/consumer_test.py: configure,
# build, run, check the output).
set(GRUG_CONSUMER_ARGS -G "${CMAKE_GENERATOR}" -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${GRUG_PREFIX} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
set(GRUG_CONSUMER_TEST /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.py)

add_test(NAME package.install
  COMMAND ${GRUG_EXPECT_RUN} 0 "install_check: [0-9]+ files installed, none naming"
          sh ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${GRUG_PREFIX})
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP grugsim_package)

# examples/grug_unit: its own sc_main, initiator, router and memory around grugsim::grug.
add_test(NAME package.grug_unit_example
  COMMAND ${GRUG_EXPECT_RUN} 0 "consumer_test: passed"
          ${GRUG_CONSUMER_TEST} grug_unit_example ${CMAKE_COMMAND} ${GRUG_PREFIX}
          ${PROJECT_SOURCE_DIR}/examples/grug_unit ${GRUG_PACKAGE_DIR}/grug_unit
          ${GRUG_CONSUMER_ARGS} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})

# firmware/examples/driver_template: cross-built with the installed toolchain file and firmware
# kit, run by the installed grugsim.
add_test(NAME package.driver_template
  COMMAND ${GRUG_EXPECT_RUN} 0 "consumer_test: passed"
          ${GRUG_CONSUMER_TEST} driver_template ${CMAKE_COMMAND} ${GRUG_PREFIX}
          ${PROJECT_SOURCE_DIR}/firmware/examples/driver_template
          ${GRUG_PACKAGE_DIR}/driver_template ${GRUG_CONSUMER_ARGS}
          --toolchain ${GRUG_PREFIX}/share/grugsim/firmware/riscv32-toolchain.cmake)

# The installed grugsim finds its default scene and frame firmware, and the view table of the
# bundled scenes, in share/grugsim.
add_test(NAME package.installed_run
  COMMAND ${GRUG_EXPECT_RUN} 0
          "scene +[^\\n]*/prefix/share/grugsim/scenes/stanford_bunny\\.glb\\n.*agreement with Embree +100\\.0000%"
          ${GRUG_PREFIX}/bin/grugsim run --width 8 --height 8 --grid 128
          --out ${GRUG_PACKAGE_DIR}/installed_run)
add_test(NAME package.installed_views
  COMMAND ${GRUG_EXPECT_RUN} 0 "kernel +grug \\(view table camera\\).*agreement with Embree +100\\.0000%"
          ${GRUG_PREFIX}/bin/grugsim run --scene ${GRUG_PREFIX}/share/grugsim/scenes/bart_robots.glb
          --width 8 --height 8 --grid 128 --out ${GRUG_PACKAGE_DIR}/installed_views)

set_tests_properties(package.grug_unit_example package.driver_template package.installed_run
                     package.installed_views PROPERTIES FIXTURES_REQUIRED grugsim_package)
set_tests_properties(package.install package.grug_unit_example package.driver_template
                     package.installed_run package.installed_views PROPERTIES LABELS package
                     TIMEOUT 180
                     ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

grug_apply_timeouts()
