# The installed package (docs/package.md), end to end: `cmake --install` into a folder of the
# build tree, checked to name neither the build nor the source tree; the GrUG unit example and
# the out-of-tree driver template built against it; the installed grugsim running its default
# scene from share/grugsim. Not with sanitizers: a consumer would need their runtime too.
if(NOT GRUG_SANITIZE STREQUAL "" OR NOT GRUG_BUILD_FIRMWARE)
  return()
endif()
set(GRUG_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR})
set(GRUG_PREFIX ${GRUG_PACKAGE_DIR}/prefix)
# The consumers' configure arguments (one shell word each: no spaces in these paths).
string(JOIN " " GRUG_CONSUMER_ARGS "-G '${CMAKE_GENERATOR}'" -DCMAKE_BUILD_TYPE=Release
       "-DCMAKE_PREFIX_PATH='${GRUG_PREFIX}'" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)

add_test(NAME package.install
  COMMAND ${GRUG_EXPECT_RUN} 0 "install_check: [0-9]+ files installed, none naming"
          sh ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${GRUG_PREFIX})
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP grugsim_package)

# examples/grug_unit: its own sc_main, initiator, router and memory around grugsim::grug.
set(GRUG_EXAMPLE_BUILD ${GRUG_PACKAGE_DIR}/grug_unit)
add_test(NAME package.grug_unit_example
  COMMAND ${GRUG_EXPECT_RUN} 0
          "GrUG unit: ID 0x47525547, version 1\\.0.*lane 2: p = \\(0\\.6, 0\\.6, 0\\.6\\) -> cell 0x[0-9a-f]{6}, group 7 .*lane 5: p = \\(2, 0, -0\\.5\\) -> cell 0x1fe020, group 6 .*outside the cube.*lane 6: p = \\(0, inf, 0\\) -> no group.*ERROR 0x3\\ngrug_unit_example: passed"
          sh -c "rm -rf '${GRUG_EXAMPLE_BUILD}' && { '${CMAKE_COMMAND}' -S '${PROJECT_SOURCE_DIR}/examples/grug_unit' -B '${GRUG_EXAMPLE_BUILD}' -DCMAKE_CXX_COMPILER='${CMAKE_CXX_COMPILER}' ${GRUG_CONSUMER_ARGS} && '${CMAKE_COMMAND}' --build '${GRUG_EXAMPLE_BUILD}'; } > '${GRUG_EXAMPLE_BUILD}.log' 2>&1 || { cat '${GRUG_EXAMPLE_BUILD}.log'; exit 97; }; '${GRUG_EXAMPLE_BUILD}/grug_unit_example'")

# firmware/examples/driver_template: cross-built with the installed toolchain file and firmware
# kit, run by the installed grugsim.
set(GRUG_DRIVER_BUILD ${GRUG_PACKAGE_DIR}/driver_template)
add_test(NAME package.driver_template
  COMMAND ${GRUG_EXPECT_RUN} 0
          "GrUG at 0x10020000: ID 0x47525547 'GRUG', version 1\\.0\\ngrug_init: GRUG_OK\\nhash-table cache: 65536 bytes, 2 ways, 64-byte lines\\n"
          sh -c "rm -rf '${GRUG_DRIVER_BUILD}' && { '${CMAKE_COMMAND}' -S '${PROJECT_SOURCE_DIR}/firmware/examples/driver_template' -B '${GRUG_DRIVER_BUILD}' --toolchain '${GRUG_PREFIX}/share/grugsim/firmware/riscv32-toolchain.cmake' ${GRUG_CONSUMER_ARGS} && '${CMAKE_COMMAND}' --build '${GRUG_DRIVER_BUILD}'; } > '${GRUG_DRIVER_BUILD}.log' 2>&1 || { cat '${GRUG_DRIVER_BUILD}.log'; exit 97; }; '${GRUG_PREFIX}/bin/grugsim' elf '${GRUG_DRIVER_BUILD}/driver.elf'")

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
