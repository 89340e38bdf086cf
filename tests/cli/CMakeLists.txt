# The grugsim command line, end to end (each test is its own process).
set(GRUG_CLI_ENV "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
set(RUN_OUT ${CMAKE_CURRENT_BINARY_DIR}/run_cornell)

# `grugsim run` writes every result file and exits 0 when every ray agrees with Embree.
add_test(NAME grugsim_run.writes_results
  COMMAND sh -c "rm -rf '${RUN_OUT}' && '$<TARGET_FILE:grugsim>' run --scene '${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb' --width 64 --height 64 --grid 128 --out '${RUN_OUT}' && for f in image.png stats.json config.json agreement.json; do test -s '${RUN_OUT}'/$f || { echo missing $f; exit 1; }; done && grep -q '\"embree.agree_fraction\"' '${RUN_OUT}/stats.json' && grep -q '\"grid\": 128' '${RUN_OUT}/config.json'")
# Both kernels on the teapot.
add_test(NAME grugsim_run.kdtree_kernel
  COMMAND grugsim run --scene ${PROJECT_SOURCE_DIR}/scenes/utah_teapot.glb --kernel kdtree
          --width 64 --height 64 --out ${CMAKE_CURRENT_BINARY_DIR}/run_teapot_kd)
set_tests_properties(grugsim_run.kdtree_kernel PROPERTIES PASS_REGULAR_EXPRESSION
  "agreement with Embree +100\\.0000%")
# A misspelt key is an error naming it and the nearest known key; nothing is traced.
add_test(NAME grugsim_run.unknown_key_message
  COMMAND sh -c "'$<TARGET_FILE:grugsim>' run --scene '${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb' --set run.gird=128 --out '${CMAKE_CURRENT_BINARY_DIR}/run_bad' 2>&1; test $? -ne 0")
set_tests_properties(grugsim_run.unknown_key_message PROPERTIES PASS_REGULAR_EXPRESSION
  "unknown config key 'run.gird' \\(did you mean 'run.grid'\\?\\)")
# A bad value names the key.
add_test(NAME grugsim_run.bad_grid
  COMMAND sh -c "'$<TARGET_FILE:grugsim>' run --scene '${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb' --grid 100 --out '${CMAKE_CURRENT_BINARY_DIR}/run_bad' 2>&1; test $? -ne 0")
set_tests_properties(grugsim_run.bad_grid PROPERTIES PASS_REGULAR_EXPRESSION
  "config key 'run.grid': expected 128, 256 or 512, got 100")
# A malformed scene file is an error naming the file.
add_test(NAME grugsim_run.bad_scene
  COMMAND sh -c "'$<TARGET_FILE:grugsim>' run --scene '${PROJECT_SOURCE_DIR}/scenes/SOURCES.md' --out '${CMAKE_CURRENT_BINARY_DIR}/run_bad' 2>&1; test $? -ne 0")
set_tests_properties(grugsim_run.bad_scene PROPERTIES PASS_REGULAR_EXPRESSION "SOURCES\\.md")

set_tests_properties(grugsim_run.writes_results grugsim_run.kdtree_kernel
                     grugsim_run.unknown_key_message grugsim_run.bad_grid grugsim_run.bad_scene
                     PROPERTIES LABELS quick ENVIRONMENT "${GRUG_CLI_ENV}")

# `grugsim kernel` on the SIMT test kernels: results, stats, fault report, input errors.
grug_add_gtest(test_cmd_kernel SOURCES test_cmd_kernel.cpp LIBS nlohmann_json::nlohmann_json)
target_include_directories(test_cmd_kernel PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(test_cmd_kernel grugsim)
