# The frame end to end: `grugsim run` with the frame firmware on the SIMT cluster, checked
# against the native reference tracers and Embree (docs/frame.md).
grug_add_gtest(test_frame SOURCES test_frame.cpp LIBS grug_frame nlohmann_json::nlohmann_json fmt::fmt SYSTEMC)
add_dependencies(test_frame grugsim)
# The secondary rays' shared arithmetic and keys (no simulation).
grug_add_gtest(test_secondary SOURCES test_secondary.cpp LIBS grug_frame)

# The frames below are cases of tests/frame/frame_run_test.py: grugsim's exit status, its
# summary and the files it writes.
set(GRUG_FRAME_RUN_TEST /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/frame_run_test.py)

# The interior scenes' default views (scenes/views.json) end to end, both kernels: every ray
# checked against the native reference and Embree; the exit status and the summary are checked.
foreach(scene bart_kitchen bart_robots)
  foreach(kernel kdtree grug)
    add_test(NAME grugsim_run.view_${scene}_${kernel}
      COMMAND ${GRUG_EXPECT_RUN} 0 "frame_run_test: passed"
              ${GRUG_FRAME_RUN_TEST} view $<TARGET_FILE:grugsim>
              ${PROJECT_SOURCE_DIR}/scenes/${scene}.glb ${kernel}
              ${CMAKE_CURRENT_BINARY_DIR}/view_${scene}_${kernel})
    set_tests_properties(grugsim_run.view_${scene}_${kernel} PROPERTIES
      LABELS quick TIMEOUT 120 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
  endforeach()
endforeach()

# The kd-tree builder's keys: a shallower tree changes the baseline's work; a bad value is an
# error naming the key (exit status 2, nothing traced).
add_test(NAME grugsim_run.kd_keys
  COMMAND ${GRUG_EXPECT_RUN} 0 "frame_run_test: passed"
          ${GRUG_FRAME_RUN_TEST} kd_keys $<TARGET_FILE:grugsim>
          ${PROJECT_SOURCE_DIR}/scenes/utah_teapot.glb ${CMAKE_CURRENT_BINARY_DIR}/kd_keys)
set_tests_properties(grugsim_run.kd_keys PROPERTIES
  LABELS quick TIMEOUT 60 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

# The Morton cell order end to end: the builder fills, the driver configures and the unit
# hashes in that order; every ray still matches the reference (which hashes the same way).
add_test(NAME grugsim_run.morton_cell_order
  COMMAND ${GRUG_EXPECT_RUN} 0 "frame_run_test: passed"
          ${GRUG_FRAME_RUN_TEST} morton $<TARGET_FILE:grugsim>
          ${PROJECT_SOURCE_DIR}/scenes/utah_teapot.glb ${CMAKE_CURRENT_BINARY_DIR}/morton)
set_tests_properties(grugsim_run.morton_cell_order PROPERTIES
  LABELS quick TIMEOUT 60 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

# A flat scene with 20,000 exact copies of one of its triangles (issue #19, item 12): the copies
# are left out of both structures (each leaf small, the run takes about a second), the GrUG loop
# takes its step where every ray meets the box in one point, and every ray agrees with Embree
# (the copies by a tie) and with the reference.
foreach(kernel kdtree grug)
  add_test(NAME grugsim_run.coincident_${kernel}
    COMMAND ${GRUG_EXPECT_RUN} 0 "frame_run_test: passed"
            ${GRUG_FRAME_RUN_TEST} coincident $<TARGET_FILE:grugsim>
            ${PROJECT_SOURCE_DIR}/tests/cli/coincident_gltf.py ${kernel}
            ${CMAKE_CURRENT_BINARY_DIR}/coincident_${kernel})
  set_tests_properties(grugsim_run.coincident_${kernel} PROPERTIES
    LABELS quick TIMEOUT 60 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
endforeach()

# The compiled-scene cache (run.scene_cache, docs/scene.md): a run on an empty cache builds and
# stores, the same run again loads and prints a hit, and both stats.json are identical apart
# from host times and the cache counters; both outputs carry the build's provenance. The second
# config.json (with its provenance object) is accepted again as --config.
add_test(NAME grugsim_run.scene_cache_hit
  COMMAND ${GRUG_EXPECT_RUN} 0 "frame_run_test: passed"
          ${GRUG_FRAME_RUN_TEST} scene_cache_hit $<TARGET_FILE:grugsim>
          ${PROJECT_SOURCE_DIR}/scenes/utah_teapot.glb ${CMAKE_CURRENT_BINARY_DIR}/scene_cache)
set_tests_properties(grugsim_run.scene_cache_hit PROPERTIES
  LABELS quick TIMEOUT 60 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

# Two runs started at once on an empty cache folder both succeed (each stores its entry under a
# temporary name and renames it into place), and a third run hits.
add_test(NAME grugsim_run.scene_cache_concurrent
  COMMAND ${GRUG_EXPECT_RUN} 0 "frame_run_test: passed"
          ${GRUG_FRAME_RUN_TEST} scene_cache_concurrent $<TARGET_FILE:grugsim>
          ${PROJECT_SOURCE_DIR}/scenes/utah_teapot.glb
          ${CMAKE_CURRENT_BINARY_DIR}/scene_cache_race)
set_tests_properties(grugsim_run.scene_cache_concurrent PROPERTIES
  LABELS quick TIMEOUT 60 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

# grugsim --version: the version, the git commit and the build type (tlm/build_info.h).
add_test(NAME grugsim.version
  COMMAND ${GRUG_EXPECT_RUN} 0 "^grugsim [0-9]+\\.[0-9]+\\.[0-9]+ \\(commit [0-9A-Za-z._/+-]+, [A-Za-z]+\\)$"
          $<TARGET_FILE:grugsim> --version)
set_tests_properties(grugsim.version PROPERTIES LABELS quick TIMEOUT 10)

grug_apply_timeouts()
