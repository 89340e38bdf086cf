# The grugsim command line, end to end (each test is its own process).
set(GRUG_CLI_ENV "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
set(RUN_OUT ${CMAKE_CURRENT_BINARY_DIR}/run_cornell)

# `grugsim run` writes every result file and exits 0 when every ray agrees with Embree
# (tests/cli/run_outputs_test.py: the output folder, also of runs that fail).
set(GRUG_RUN_OUTPUTS_TEST /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_outputs_test.py)
add_test(NAME grugsim_run.writes_results
  COMMAND ${GRUG_EXPECT_RUN} 0 "run_outputs_test: passed"
          ${GRUG_RUN_OUTPUTS_TEST} writes_results $<TARGET_FILE:grugsim>
          ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb ${RUN_OUT})
# Both kernels on the teapot.
add_test(NAME grugsim_run.kdtree_kernel
  COMMAND ${GRUG_EXPECT_RUN} 0 "agreement with Embree +100\\.0000%"
          $<TARGET_FILE:grugsim> run --scene ${PROJECT_SOURCE_DIR}/scenes/utah_teapot.glb
          --kernel kdtree --width 64 --height 64 --out ${CMAKE_CURRENT_BINARY_DIR}/run_teapot_kd)
# A misspelt key is an error naming it and the nearest known key; nothing is traced.
add_test(NAME grugsim_run.unknown_key_message
  COMMAND ${GRUG_EXPECT_RUN} 2 "unknown config key 'run.gird' \\(did you mean 'run.grid'\\?\\)"
          $<TARGET_FILE:grugsim> run --scene ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb
          --set run.gird=128
          --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad)
# A bad value names the key.
add_test(NAME grugsim_run.bad_grid
  COMMAND ${GRUG_EXPECT_RUN} 2 "config key 'run.grid': expected 128, 256 or 512, got 100"
          $<TARGET_FILE:grugsim> run --scene ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb
          --grid 100
          --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad)
# grugsim scene takes the same grids as grugsim run: the unit's (grug::unit_grids()).
grug_cli_test(grugsim_scene.grid_not_the_units 2 "--grid: 64 not in \\{128,256,512\\}"
              scene ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb --grid 64)
# A malformed scene file is an error naming the file.
add_test(NAME grugsim_run.bad_scene
  COMMAND ${GRUG_EXPECT_RUN} 2 "SOURCES\\.md"
          $<TARGET_FILE:grugsim> run --scene ${PROJECT_SOURCE_DIR}/scenes/SOURCES.md --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad)

# Issue 19: no wrong answer, no crash, no silent loss. Each case checks the exit status and
# the message (tests/support/expect_run.sh, or the script of its cases).
set(GRUG_BAD ${CMAKE_CURRENT_BINARY_DIR}/bad_inputs)
set(GRUG_BAD_SCENES ${CMAKE_CURRENT_SOURCE_DIR}/scenes)
set(GRUG_CORNELL ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb)
# Scene files that tests/cli/bad_scene_test.py writes: JSON nested 30,000 deep (60 KB)
# overflowed the parser's stack (SIGSEGV), refused first; an empty file, and random bytes named
# .glb: what the file is not, no raw bytes quoted.
set(GRUG_BAD_SCENE_TEST /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bad_scene_test.py)
foreach(case deep_json_gltf deep_json_glb empty_file random_bytes_glb)
  add_test(NAME grugsim_scene.${case}
    COMMAND ${GRUG_EXPECT_RUN} 0 "bad_scene_test: passed"
            ${GRUG_BAD_SCENE_TEST} ${case} $<TARGET_FILE:grugsim> ${GRUG_BAD})
endforeach()
# scene --verify fails (status 1) when a tracer's agreement with Embree is below the threshold:
# the bunny's default view has 3 edge rays in 262,144 that Wald's test misses (in every tracer:
# the kd-tree, the BVH and GrUG with kd or BVH subtrees).
grug_cli_test(grugsim_scene.verify_below_threshold 1
              "^grugsim scene: agreement with Embree below 100\\.0000%: the kd-tree 99\\.9989%, the BVH 99\\.9989%, GrUG grid 128 99\\.9989%$"
              scene ${PROJECT_SOURCE_DIR}/scenes/stanford_bunny.glb --verify --grid 128
              --agree-threshold 1)
grug_cli_test(grugsim_scene.verify_bvh_below_threshold 1
              "^grugsim scene: agreement with Embree below 100\\.0000%: the kd-tree 99\\.9989%, the BVH 99\\.9989%, GrUG\\+BVH grid 128 99\\.9989%$"
              scene ${PROJECT_SOURCE_DIR}/scenes/stanford_bunny.glb --verify --grid 128
              --subtree bvh --agree-threshold 1)
grug_cli_test(grugsim_scene.verify_bvh_passes 0
              "^  verify grug_bvh128 262141 of 262144 rays agree with Embree \\(99\\.9989%"
              scene ${PROJECT_SOURCE_DIR}/scenes/stanford_bunny.glb --verify --grid 128
              --subtree both)
grug_cli_test(grugsim_scene.subtree_not_known 2 "--subtree: octree not in \\{kd,bvh,both\\}"
              scene ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb --subtree octree)
grug_cli_test(grugsim_scene.verify_passes 0
              "^  verify grug128 262141 of 262144 rays agree with Embree \\(99\\.9989%"
              scene ${PROJECT_SOURCE_DIR}/scenes/stanford_bunny.glb --verify --grid 128)
# Scenes that cannot be normalised or traced name the real cause.
add_test(NAME grugsim_scene.all_degenerate
  COMMAND ${GRUG_EXPECT_RUN} 2
          "all_degenerate\\.gltf: all 2 triangles are degenerate \\(zero area after normalisation\\): nothing can be hit"
          $<TARGET_FILE:grugsim> scene ${GRUG_BAD_SCENES}/all_degenerate.gltf --grid 128)
add_test(NAME grugsim_scene.extent_underflow
  COMMAND ${GRUG_EXPECT_RUN} 2
          "extent_underflow\\.gltf: the scene is too small to scale into \\[-1, 1\\] in float: bounds .*, the longest side 2e-40 \\(at least 2\\.351e-38\\); scale the model up"
          $<TARGET_FILE:grugsim> scene ${GRUG_BAD_SCENES}/extent_underflow.gltf --grid 128)
add_test(NAME grugsim_scene.extent_overflow
  COMMAND ${GRUG_EXPECT_RUN} 2
          "extent_overflow\\.gltf: the scene is too large to scale into \\[-1, 1\\] in float: bounds .*, the longest side 3e\\+38 \\(at most 1\\.675e\\+38\\); scale the model down"
          $<TARGET_FILE:grugsim> scene ${GRUG_BAD_SCENES}/extent_overflow.gltf --grid 128)
# Far cameras aborted in Embree's ray check and lost the frame: refused before the run.
add_test(NAME grugsim_run.far_gltf_camera
  COMMAND ${GRUG_EXPECT_RUN} 2
          "far_camera\\.gltf: glTF camera: camera position \\([^)]*\\) in normalised scene units is not finite or is farther than 1024 from the scene centre"
          $<TARGET_FILE:grugsim> run --scene ${GRUG_BAD_SCENES}/far_camera.gltf --width 8 --height 8
          --grid 128 --out ${GRUG_BAD}/run_far_gltf)
add_test(NAME grugsim_run.far_camera_pos
  COMMAND ${GRUG_EXPECT_RUN} 2
          "--camera-pos/--camera-target/--fov \\(scene units; the camera may be up to [0-9.e+]+ from the scene centre \\([^)]*\\) on an axis\\): camera position \\([^)]*\\) in normalised scene units is not finite or is farther than 1024"
          $<TARGET_FILE:grugsim> run --scene ${GRUG_CORNELL} --width 8 --height 8 --grid 128
          --camera-pos 2e18,0,0 --out ${GRUG_BAD}/run_far_pos)
# Global memory smaller than the image names the key and the size needed.
add_test(NAME grugsim_run.memory_too_small
  COMMAND ${GRUG_EXPECT_RUN} 2
          "config key 'memory\\.size_bytes': global memory \\[0x80000000, 0x80001000\\) \\(4096 bytes\\) is too small for the scene's memory image \\[0x90000000, 0x[0-9a-f]+\\) \\([0-9]+ bytes of scene and frame outputs\\); it needs at least [0-9]+ bytes"
          $<TARGET_FILE:grugsim> run --scene ${GRUG_CORNELL} --width 8 --height 8 --grid 128
          --set memory.size_bytes=4096 --out ${GRUG_BAD}/run_small_memory)
# An output that cannot be written (a folder named image.png) is reported and the exit status
# is 1; every other output is still written.
add_test(NAME grugsim_run.output_write_failure
  COMMAND ${GRUG_EXPECT_RUN} 0 "run_outputs_test: passed"
          ${GRUG_RUN_OUTPUTS_TEST} output_write_failure $<TARGET_FILE:grugsim> ${GRUG_CORNELL}
          ${GRUG_BAD}/run_blocked_png)
# grugsim scene --json: the figures as stats with units, read back.
add_test(NAME grugsim_scene.json
  COMMAND ${GRUG_EXPECT_RUN} 0 "scene_json_test: passed"
          /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scene_json_test.py
          $<TARGET_FILE:grugsim> ${GRUG_CORNELL} ${CMAKE_CURRENT_BINARY_DIR}/scene.json)
# grugsim scene with the BVH baseline and GrUG's BVH subtrees (--subtree both, bvh): the figures
# and agreements printed and in the JSON file (tests/cli/scene_bvh_test.py).
foreach(case both bvh_only)
  add_test(NAME grugsim_scene.bvh_${case}
    COMMAND ${GRUG_EXPECT_RUN} 0 "scene_bvh_test: passed"
            /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scene_bvh_test.py ${case}
            $<TARGET_FILE:grugsim> ${GRUG_CORNELL} ${CMAKE_CURRENT_BINARY_DIR}/scene_bvh)
  set_tests_properties(grugsim_scene.bvh_${case} PROPERTIES LABELS quick
                       ENVIRONMENT "${GRUG_CLI_ENV}")
endforeach()
# grugsim scene --json to a full disk is an error naming the file, not a silent exit 0.
add_test(NAME grugsim_scene.json_write_failure
  COMMAND ${GRUG_EXPECT_RUN} 1 "grugsim: error: /dev/full: writing the JSON file failed"
          $<TARGET_FILE:grugsim> scene ${GRUG_CORNELL} --grid 128 --json /dev/full)
# A frame firmware that never ends (fault_runaway.elf loops forever) is stopped by the default
# watchdog (run.max_cycles, 10 M + 20 k per ray) with exit status 3, and the outputs are written.
set(GRUG_RUNAWAY_FW ${PROJECT_BINARY_DIR}/firmware/tests/fault_runaway.elf)
add_test(NAME grugsim_run.watchdog
  COMMAND ${GRUG_EXPECT_RUN} 0 "run_outputs_test: passed"
          ${GRUG_RUN_OUTPUTS_TEST} watchdog $<TARGET_FILE:grugsim> ${GRUG_CORNELL}
          ${GRUG_BAD}/run_watchdog ${GRUG_RUNAWAY_FW})
# SIGINT (Ctrl-C) during a run without a watchdog (sent once config.json exists) stops the
# frame between slices: the report, every output, exit status 130.
add_test(NAME grugsim_run.sigint_writes_outputs
  COMMAND ${GRUG_EXPECT_RUN} 0 "run_outputs_test: passed"
          ${GRUG_RUN_OUTPUTS_TEST} sigint $<TARGET_FILE:grugsim> ${GRUG_CORNELL}
          ${GRUG_BAD}/run_sigint ${GRUG_RUNAWAY_FW})
set_tests_properties(grugsim_run.watchdog grugsim_run.sigint_writes_outputs
                     PROPERTIES LABELS quick ENVIRONMENT "${GRUG_CLI_ENV}" TIMEOUT 120)

set_tests_properties(grugsim_run.writes_results grugsim_run.kdtree_kernel
                     grugsim_run.unknown_key_message grugsim_run.bad_grid grugsim_run.bad_scene
                     grugsim_scene.deep_json_gltf grugsim_scene.deep_json_glb
                     grugsim_run.far_gltf_camera grugsim_run.far_camera_pos
                     grugsim_run.output_write_failure grugsim_scene.empty_file
                     grugsim_scene.random_bytes_glb grugsim_scene.all_degenerate
                     grugsim_scene.extent_underflow grugsim_scene.extent_overflow
                     grugsim_run.memory_too_small grugsim_scene.json_write_failure grugsim_scene.json
                     PROPERTIES LABELS quick ENVIRONMENT "${GRUG_CLI_ENV}")

# The study and plot scripts, with the venv that tools/setup.sh makes (it sees matplotlib).
if(EXISTS ${PROJECT_SOURCE_DIR}/.venv/bin/python)
  set(GRUG_VENV_PYTHON ${PROJECT_SOURCE_DIR}/.venv/bin/python)
  # The study and plot scripts' tests (tests/cli/tools_test.py) run them with the venv.
  set(GRUG_TOOLS_TEST /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools_test.py)
  set(GRUG_TOOLS ${GRUG_VENV_PYTHON} ${PROJECT_SOURCE_DIR}/tools)
  # Every series, breakdown and histogram of the Cornell run above, and its function profile.
  add_test(NAME tools.plot_stats
    COMMAND ${GRUG_EXPECT_RUN} 0 "tools_test: passed"
            ${GRUG_TOOLS_TEST} plot_stats ${GRUG_TOOLS} ${RUN_OUT}/stats.json)
  set_tests_properties(grugsim_run.writes_results PROPERTIES FIXTURES_SETUP cornell_run)
  set_tests_properties(tools.plot_stats PROPERTIES FIXTURES_REQUIRED cornell_run)
  # A file that is not a stats file is refused, naming it.
  add_test(NAME tools.plot_stats_bad_input
    COMMAND ${GRUG_EXPECT_RUN} nonzero "config\\.json: not a stats file"
            ${GRUG_VENV_PYTHON} ${PROJECT_SOURCE_DIR}/tools/plot_stats.py ${RUN_OUT}/config.json)
  set_tests_properties(tools.plot_stats_bad_input PROPERTIES FIXTURES_REQUIRED cornell_run)
  # Both kernels at quanta 1 and 256 on a small frame: every run passes its checks and draws
  # the image of the quantum-1 run; the table and the figure are written.
  set(QUANTUM_OUT ${CMAKE_CURRENT_BINARY_DIR}/study_quantum)
  add_test(NAME tools.study_quantum
    COMMAND ${GRUG_EXPECT_RUN} 0 "tools_test: passed"
            ${GRUG_TOOLS_TEST} study_quantum ${GRUG_TOOLS} $<TARGET_FILE_DIR:grugsim>
            ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb ${QUANTUM_OUT})
  # The same study over the interleaving window at the default quantum.
  add_test(NAME tools.study_interleave
    COMMAND ${GRUG_EXPECT_RUN} 0 "tools_test: passed"
            ${GRUG_TOOLS_TEST} study_interleave ${GRUG_TOOLS} $<TARGET_FILE_DIR:grugsim>
            ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb ${QUANTUM_OUT}_interleave)
  # The secondary-ray study on the Cornell box, both kernels, with its tables and figures.
  add_test(NAME tools.study_secondary
    COMMAND ${GRUG_EXPECT_RUN} 0 "tools_test: passed"
            ${GRUG_TOOLS_TEST} study_secondary ${GRUG_TOOLS} $<TARGET_FILE_DIR:grugsim>
            ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb ${CMAKE_CURRENT_BINARY_DIR}/study_secondary)
  # The frame study on the Cornell box, both kernels, with its figure.
  set(FRAME_STUDY_OUT ${CMAKE_CURRENT_BINARY_DIR}/study_frame)
  add_test(NAME tools.study_frame
    COMMAND ${GRUG_EXPECT_RUN} 0 "tools_test: passed"
            ${GRUG_TOOLS_TEST} study_frame ${GRUG_TOOLS} $<TARGET_FILE_DIR:grugsim>
            ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb ${FRAME_STUDY_OUT})
  # The paper study on the two smallest scenes at 16x16 (the teapot timed too): every run passes its checks; the report,
  # the CSV files and the figures are written.
  set(PAPER_OUT ${CMAKE_CURRENT_BINARY_DIR}/paper)
  add_test(NAME tools.paper
    COMMAND ${GRUG_EXPECT_RUN} 0 "tools_test: passed"
            ${GRUG_TOOLS_TEST} paper ${GRUG_TOOLS} $<TARGET_FILE_DIR:grugsim> ${PAPER_OUT})
  # A sweep on a real Dask cluster (a scheduler and two workers on localhost, one killed
  # mid-sweep) against the same points run serially; resuming; the plot (docs/sweep.md).
  add_test(NAME tools.sweep_cluster
    COMMAND ${GRUG_EXPECT_RUN} 0 "sweep_cluster_test: passed"
            ${GRUG_VENV_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cluster_test.py
            $<TARGET_FILE:grugsim> ${CMAKE_CURRENT_BINARY_DIR}/sweep_cluster)
  set_tests_properties(tools.sweep_cluster PROPERTIES TIMEOUT 180)
  # A spec with an unknown field, and one naming a missing scene: errors naming the spec.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/sweep_bad_field.json "{\"scene\": [\"a.glb\"]}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/sweep_bad_scene.json "{\"scenes\": [\"missing.glb\"]}")
  add_test(NAME tools.sweep_bad_spec
    COMMAND ${GRUG_EXPECT_RUN} 1
            "sweep: error: .*sweep_bad_field\\.json: unknown spec field\\(s\\) scene; expected"
            ${GRUG_VENV_PYTHON} ${PROJECT_SOURCE_DIR}/tools/sweep.py
            ${CMAKE_CURRENT_BINARY_DIR}/sweep_bad_field.json --out ${CMAKE_CURRENT_BINARY_DIR}/sweep_bad)
  add_test(NAME tools.sweep_missing_scene
    COMMAND ${GRUG_EXPECT_RUN} 1
            "sweep: error: .*sweep_bad_scene\\.json: scene 'missing\\.glb' not found"
            ${GRUG_VENV_PYTHON} ${PROJECT_SOURCE_DIR}/tools/sweep.py
            ${CMAKE_CURRENT_BINARY_DIR}/sweep_bad_scene.json --out ${CMAKE_CURRENT_BINARY_DIR}/sweep_bad)
  # A point that fails (a bad grid) is a row with its status and stderr tail; the other point
  # runs, and the sweep exits 1.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/sweep_failing.json
       "{\"scenes\": [\"${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb\"], \"width\": 8, \"height\": 8, \"set\": {\"run.grid\": [128, 100]}}")
  add_test(NAME tools.sweep_failed_point
    COMMAND ${GRUG_EXPECT_RUN} 0 "tools_test: passed"
            ${GRUG_TOOLS_TEST} sweep_failed_point ${GRUG_TOOLS} $<TARGET_FILE:grugsim>
            ${CMAKE_CURRENT_BINARY_DIR}/sweep_failing.json ${CMAKE_CURRENT_BINARY_DIR}/sweep_failing)
  set_tests_properties(tools.plot_stats tools.plot_stats_bad_input tools.study_quantum
                       tools.study_interleave tools.study_secondary
                       tools.study_frame tools.paper tools.sweep_cluster tools.sweep_bad_spec
                       tools.sweep_missing_scene tools.sweep_failed_point PROPERTIES LABELS quick
                       ENVIRONMENT "${GRUG_CLI_ENV}")
endif()

# `grugsim kernel` on the SIMT test kernels: results, stats, fault report, input errors.
grug_add_gtest(test_cmd_kernel SOURCES test_cmd_kernel.cpp LIBS nlohmann_json::nlohmann_json)
target_include_directories(test_cmd_kernel PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(test_cmd_kernel grugsim)

# Counts on the command line follow their config keys' rule: a negative or out-of-range value is
# an error naming the flag (exit status 2), never "no limit"; 0 is the keys' "no limit".
set(GRUG_HELLO_ELF ${PROJECT_BINARY_DIR}/firmware/tests/test_hello.elf)
set(GRUG_KERNELS_ELF ${PROJECT_BINARY_DIR}/firmware/simt/tests/simt_test_kernels.elf)
set(GRUG_COUNT_RANGE "expected an integer from 0 to 18446744073709551615 \\(0: no limit\\)")
grug_cli_test(grugsim_elf.max_instructions_minus_one 2
              "^grugsim: error: --max-instructions .-1.: ${GRUG_COUNT_RANGE}$"
              elf --max-instructions -1 ${GRUG_HELLO_ELF})
grug_cli_test(grugsim_elf.max_instructions_minus_1000 2
              "^grugsim: error: --max-instructions .-1000.: ${GRUG_COUNT_RANGE}$"
              elf --max-instructions=-1000 ${GRUG_HELLO_ELF})
grug_cli_test(grugsim_elf.max_instructions_two_to_the_64 2
              "^grugsim: error: --max-instructions .18446744073709551616.: ${GRUG_COUNT_RANGE}$"
              elf --max-instructions 18446744073709551616 ${GRUG_HELLO_ELF})
grug_cli_test(grugsim_elf.max_instructions_not_a_number 2
              "^grugsim: error: --max-instructions .12abc.: ${GRUG_COUNT_RANGE}$"
              elf --max-instructions 12abc ${GRUG_HELLO_ELF})
grug_cli_test(grugsim_elf.max_instructions_set_minus_one 2
              "config key .host.max_instructions. \\(--set\\): invalid value .-1. for type uint64: out of range"
              elf --set host.max_instructions=-1 ${GRUG_HELLO_ELF})
grug_cli_test(grugsim_elf.max_instructions_zero_is_no_limit 0 "^hello 42 grug 3.25$"
              elf --max-instructions 0 ${GRUG_HELLO_ELF})
# The flag is a shorthand for the key, and --set is applied after it.
grug_cli_test(grugsim_elf.max_instructions_set_wins 3 "runaway: 100 instructions executed"
              elf --max-instructions 0 --set host.max_instructions=100 ${GRUG_HELLO_ELF})
grug_cli_test(grugsim_elf.max_instructions_limit 3 "runaway: 100 instructions executed"
              elf --max-instructions 100 ${GRUG_HELLO_ELF})
grug_cli_test(grugsim_kernel.max_instructions_minus_one 2
              "^grugsim: error: --max-instructions .-1.: ${GRUG_COUNT_RANGE}$"
              kernel --threads 32 --max-instructions -1 ${GRUG_KERNELS_ELF})
grug_cli_test(grugsim_kernel.max_instructions_set_minus_one 2
              "config key .simt.max_instructions. \\(--set\\): invalid value .-1. for type uint64: out of range"
              kernel --threads 32 --set simt.max_instructions=-1 ${GRUG_KERNELS_ELF})
# --threads is bounded (4096 x 4096): 2^32 - 1 threads is an error, not std::bad_alloc.
set(GRUG_THREADS_RANGE "expected an integer from 1 to 16777216$")
grug_cli_test(grugsim_kernel.threads_too_many 2
              "^grugsim: error: --threads .4294967295.: ${GRUG_THREADS_RANGE}"
              kernel --threads 4294967295 ${GRUG_KERNELS_ELF})
grug_cli_test(grugsim_kernel.threads_one_too_many 2
              "^grugsim: error: --threads .16777217.: ${GRUG_THREADS_RANGE}"
              kernel --threads 16777217 ${GRUG_KERNELS_ELF})
grug_cli_test(grugsim_kernel.threads_negative 2
              "^grugsim: error: --threads .-4.: ${GRUG_THREADS_RANGE}"
              kernel --threads -4 ${GRUG_KERNELS_ELF})
grug_cli_test(grugsim_kernel.threads_zero 2
              "^grugsim: error: --threads .0.: ${GRUG_THREADS_RANGE}"
              kernel --threads 0 ${GRUG_KERNELS_ELF})
# Numbers are decimal or 0x hexadecimal, as in the config keys: a leading 0 is not octal
# (0100000000 would be 16777216 in octal, inside the range).
grug_cli_test(grugsim_kernel.threads_leading_zero_is_decimal 2
              "^grugsim: error: --threads .0100000000.: ${GRUG_THREADS_RANGE}"
              kernel --threads 0100000000 ${GRUG_KERNELS_ELF})
grug_cli_test(grugsim_kernel.threads_hex 2
              "^grugsim: error: --threads .0x1000001.: ${GRUG_THREADS_RANGE}"
              kernel --threads 0x1000001 ${GRUG_KERNELS_ELF})
grug_cli_test(grugsim_run.width_negative 2
              "config key .run.width. \\(--set\\): invalid value .-1. for type uint32: out of range"
              run --width -1 --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad)

# The exit statuses (docs/cli.md), one real command each beside the cases above: 1, a check
# failed (a frame firmware that exits 0 without tracing a ray: every ray disagrees); 2, a
# command line CLI11 refuses (unknown flag, no subcommand, a --config file that does not
# exist); 0 for --help.
grug_cli_test(grugsim.status_check_failed 1
              "agreement with Embree +0\\.0000% \\(64 disagree, 0 ties\\)  BELOW THE THRESHOLD 0\\.9999$"
              run --scene ${GRUG_CORNELL} --width 8 --height 8 --grid 128
              --set run.firmware=${GRUG_HELLO_ELF} --out ${CMAKE_CURRENT_BINARY_DIR}/status_check)
grug_cli_test(grugsim.status_unknown_flag 2 "^The following argument was not expected: --no-such-flag$"
              run --no-such-flag)
grug_cli_test(grugsim.status_no_subcommand 2 "^A subcommand is required$")
grug_cli_test(grugsim.status_missing_config_file 2 "^--config: File does not exist: .*/no_such\\.json$"
              run --config ${CMAKE_CURRENT_BINARY_DIR}/no_such.json)
grug_cli_test(grugsim.status_help 0 "^grugsim: virtual platform of the GrUG ray-traversal accelerator$"
              --help)

# `grugsim config --list`: the keys the models declare, filtered by prefix, as a table or JSON;
# an unknown prefix or key is an error.
grug_cli_test(grugsim_config.list_prefix 0
              "^grug\\.cache\\.size +uint64 +65536 +hash-table cache capacity in bytes$"
              config --list grug.cache)
grug_cli_test(grugsim_config.list_enum 0
              "^grug\\.cache\\.replacement +enum +\"lru\" +.*\\(one of: lru, fifo, random\\)$"
              config --list grug.cache.replacement)
grug_cli_test(grugsim_config.list_json 0 "^  \"run\\.grid\": \\{$" config --list --json run.grid)
grug_cli_test(grugsim_config.list_json_set 0 "^    \"source\": \"--set\",$"
              config --list --json memory.modules --set memory.modules=4)
grug_cli_test(grugsim_config.list_unknown_prefix 2
              "^grugsim config: no configuration key starts with 'nope'$" config --list nope)
grug_cli_test(grugsim_config.list_unknown_key 2
              "unknown config key 'grug\\.cache\\.sise' \\(did you mean 'grug\\.cache\\.size'\\?\\)"
              config --list --set grug.cache.sise=1)
# Every key the docs name exists (or is a statistic or an instruction).
add_test(NAME docs.config_keys
  COMMAND ${GRUG_EXPECT_RUN} 0 "docs_keys_test: passed"
          /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs_keys_test.py $<TARGET_FILE:grugsim>
          ${CMAKE_CURRENT_BINARY_DIR}/docs_keys)
set_tests_properties(docs.config_keys PROPERTIES LABELS quick TIMEOUT 120
                     ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

# Contention features end to end: per-initiator attribution, DRAM timing, traffic generators,
# auto-width histograms, determinism, tools/initiators.py and the generator-overlap error.
add_test(NAME grugsim_run.contention
  COMMAND ${GRUG_EXPECT_RUN} 0 "contention_test: passed"
          /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/contention_test.py $<TARGET_FILE:grugsim>
          ${CMAKE_CURRENT_BINARY_DIR}/contention)
set_tests_properties(grugsim_run.contention PROPERTIES LABELS quick TIMEOUT 60
                     ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

# run.exr and run.heatmaps: the fixture writes the per-pixel buffers, the test reads them back.
add_test(NAME grugsim_run.pixel_buffers
  COMMAND ${GRUG_EXPECT_RUN} 0 "wrote .*depth\\.exr, triangle_id\\.exr, work\\.exr, heat_down_steps\\.png, heat_tests\\.png, heat_groups\\.png"
          $<TARGET_FILE:grugsim> run --scene ${PROJECT_SOURCE_DIR}/scenes/stanford_bunny.glb
          --grid 128 --width 32 --height 32 --set run.exr=true --set run.heatmaps=true
          --out ${CMAKE_CURRENT_BINARY_DIR}/pixel_buffers)
set_tests_properties(grugsim_run.pixel_buffers PROPERTIES LABELS quick TIMEOUT 60
                     FIXTURES_SETUP pixel_buffers ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
# One test, registered by hand (not discovered) so that it can require the fixture.
add_executable(test_pixel_buffers test_pixel_buffers.cpp)
target_link_libraries(test_pixel_buffers PRIVATE grug_test_sc_main GTest::gtest
                      PkgConfig::GRUG_OIIO nlohmann_json::nlohmann_json grug_warnings)
target_compile_definitions(test_pixel_buffers PRIVATE GRUG_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_test(NAME PixelBuffers.HoldTheFramesFigures COMMAND test_pixel_buffers)
set_tests_properties(PixelBuffers.HoldTheFramesFigures PROPERTIES LABELS quick TIMEOUT 60
                     FIXTURES_REQUIRED pixel_buffers)

# Log verbosity: -v shows the models' info lines, -q none but errors, --log-file gets every
# line down to debug; a log file that cannot be opened is an error before anything runs.
grug_cli_test(grugsim.verbose 0 "^\\[info\\] simt: kernel at 0x[0-9a-f]+ done: 64 threads"
              -v run --scene ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb --width 8 --height 8
              --out ${CMAKE_CURRENT_BINARY_DIR}/log_verbose)
set(GRUG_LOG_TEST /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/log_test.py)
add_test(NAME grugsim.log_file
  COMMAND ${GRUG_EXPECT_RUN} 0 "log_test: passed"
          ${GRUG_LOG_TEST} log_file $<TARGET_FILE:grugsim>
          ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb ${CMAKE_CURRENT_BINARY_DIR}/log_file.txt
          ${CMAKE_CURRENT_BINARY_DIR}/log_file)
set_tests_properties(grugsim.log_file PROPERTIES LABELS quick TIMEOUT 60
                     ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
grug_cli_test(grugsim.log_file_unwritable 2
              "^grugsim: error: --log-file .*/no/such/dir/x\\.txt: cannot open for writing: No such file or directory$"
              --log-file ${CMAKE_CURRENT_BINARY_DIR}/no/such/dir/x.txt run
              --out ${CMAKE_CURRENT_BINARY_DIR}/log_bad)

# The trace and the register-access log (docs/trace.md): a gzip trace with its tracks, the
# driver's register writes in registers.log, a cycle window, an initiator filter, a faulted run.
add_test(NAME grugsim_run.trace_and_register_log
  COMMAND ${GRUG_EXPECT_RUN} 0 "trace_test: passed"
          /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/trace_test.py $<TARGET_FILE:grugsim>
          ${CMAKE_CURRENT_BINARY_DIR}/trace_test ${PROJECT_SOURCE_DIR}/scenes/cornell_box.glb
          ${GRUG_RUNAWAY_FW})
set_tests_properties(grugsim_run.trace_and_register_log PROPERTIES LABELS quick TIMEOUT 60
                     ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
# The register log of a bus-error test ELF: the write to sim-control's read-only ID register
# and its byte read are logged with their error responses, the good read with OK.
set(GRUG_BUS_ERRORS_ELF ${PROJECT_BINARY_DIR}/firmware/tests/test_bus_errors.elf)
add_test(NAME grugsim_elf.register_log_bus_errors
  COMMAND ${GRUG_EXPECT_RUN} 0 "log_test: passed"
          ${GRUG_LOG_TEST} register_log $<TARGET_FILE:grugsim> ${GRUG_BUS_ERRORS_ELF}
          ${CMAKE_CURRENT_BINARY_DIR}/bus_errors_registers.log)
set_tests_properties(grugsim_elf.register_log_bus_errors PROPERTIES LABELS quick TIMEOUT 60
                     ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
# A command without an output folder needs the file; a block that does not exist is named.
grug_cli_test(grugsim_elf.register_log_needs_a_file 2
              "config key 'log\\.registers_file': required with log\\.registers for a command without an output folder"
              elf --set log.registers=grug ${GRUG_HELLO_ELF})
grug_cli_test(grugsim_run.register_log_unknown_block 2
              "config key 'log\\.registers': 'irq' is not a block \\(one of: sim_control, uart, irq_controller, simt, grug, all\\)"
              run --set log.registers=grug,irq --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad)
grug_cli_test(grugsim_run.light_not_a_point 2
              "config key 'run\\.light': expected auto or x,y,z \\(three finite numbers\\), got '1,2'"
              run --set run.shadows=true --set run.light=1,2 --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad)
grug_cli_test(grugsim_run.interleave_zero 2
              "^grugsim: error: simt\\.interleave_cycles: must be at least 1"
              run --set simt.interleave_cycles=0 --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad)
grug_cli_test(grugsim_run.trace_unknown_source 2
              "config key 'trace\\.sources': 'dram' is not a source \\(bus, memory, grug, simt\\)"
              run --set trace.sources=bus,dram --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad)

# The host core's GDB stub (docs/gdb.md) driven by Debian's gdb-multiarch in batch mode and by a
# raw RSP client (tests/cli/gdb_test.py): each case one grugsim on a free port, both exit
# statuses and both outputs checked.
set(GRUG_GDB_ELF ${PROJECT_BINARY_DIR}/firmware/tests/test_gdb_target.elf)
set(GRUG_GDB_TEST /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/gdb_test.py)
add_test(NAME grugsim_gdb.session
  COMMAND ${GRUG_EXPECT_RUN} 0 "gdb_test: passed"
          ${GRUG_GDB_TEST} session $<TARGET_FILE:grugsim> ${GRUG_GDB_ELF})
add_test(NAME grugsim_gdb.fault
  COMMAND ${GRUG_EXPECT_RUN} 0 "gdb_test: passed"
          ${GRUG_GDB_TEST} fault $<TARGET_FILE:grugsim>
          ${PROJECT_BINARY_DIR}/firmware/tests/fault_load.elf)
add_test(NAME grugsim_gdb.detach
  COMMAND ${GRUG_EXPECT_RUN} 0 "gdb_test: passed"
          ${GRUG_GDB_TEST} detach $<TARGET_FILE:grugsim> ${GRUG_GDB_ELF})
add_test(NAME grugsim_gdb.kill_run
  COMMAND ${GRUG_EXPECT_RUN} 0 "gdb_test: passed"
          ${GRUG_GDB_TEST} kill_run $<TARGET_FILE:grugsim> ${GRUG_CORNELL}
          ${CMAKE_CURRENT_BINARY_DIR}/gdb_kill_run)
add_test(NAME grugsim_gdb.run_interrupt_in_wfi
  COMMAND ${GRUG_EXPECT_RUN} 0 "gdb_test: passed"
          ${GRUG_GDB_TEST} run_interrupt $<TARGET_FILE:grugsim>
          ${PROJECT_SOURCE_DIR}/scenes/stanford_bunny.glb ${CMAKE_CURRENT_BINARY_DIR}/gdb_run_interrupt)
add_test(NAME grugsim_gdb.simt_threads
  COMMAND ${GRUG_EXPECT_RUN} 0 "gdb_test: passed"
          ${GRUG_GDB_TEST} simt_threads $<TARGET_FILE:grugsim> ${GRUG_CORNELL}
          ${CMAKE_CURRENT_BINARY_DIR}/gdb_simt_threads)
add_test(NAME grugsim_gdb.rsp_interrupt_disconnect
  COMMAND ${GRUG_EXPECT_RUN} 0 "gdb_test: passed"
          ${GRUG_GDB_TEST} rsp $<TARGET_FILE:grugsim> ${GRUG_RUNAWAY_FW})
add_test(NAME grugsim_gdb.port_in_use
  COMMAND ${GRUG_EXPECT_RUN} 0 "gdb_test: passed"
          ${GRUG_GDB_TEST} port_in_use $<TARGET_FILE:grugsim> ${GRUG_GDB_ELF})
set_tests_properties(grugsim_gdb.session grugsim_gdb.fault grugsim_gdb.detach grugsim_gdb.kill_run
                     grugsim_gdb.run_interrupt_in_wfi grugsim_gdb.simt_threads
                     grugsim_gdb.rsp_interrupt_disconnect
                     grugsim_gdb.port_in_use
                     PROPERTIES LABELS quick TIMEOUT 120 ENVIRONMENT "${GRUG_CLI_ENV}")
# A bad address is an error naming it and the port before the run; grugsim kernel refuses
# --gdb (its host core runs no program).
grug_cli_test(grugsim_gdb.bad_address 2
              "^grugsim: error: GDB stub \\(gdb\\.address, gdb\\.port\\): cannot listen on no\\.such\\.host\\.invalid port 1234: bad address: "
              elf --gdb 1234 --set gdb.address=no.such.host.invalid ${GRUG_GDB_ELF})
grug_cli_test(grugsim_gdb.kernel_refused 2
              "^grugsim: error: --gdb / gdb\\.port: the GDB stub debugs the host core, which runs no program in grugsim kernel"
              kernel --threads 32 --gdb 1234 ${GRUG_KERNELS_ELF})

grug_apply_timeouts()
