# The frame end to end: `grugsim run` with the frame firmware on the SIMT cluster, checked
# against the native reference tracers and Embree (docs/frame.md).
grug_add_gtest(test_frame SOURCES test_frame.cpp LIBS grug_frame nlohmann_json::nlohmann_json fmt::fmt SYSTEMC)
add_dependencies(test_frame grugsim)

# The interior scenes' default views (scenes/views.json) end to end, both kernels: every ray
# checked against the native reference and Embree; the exit status and the summary are checked.
foreach(scene bart_kitchen bart_robots)
  foreach(kernel kdtree grug)
    add_test(NAME grugsim_run.view_${scene}_${kernel}
      COMMAND sh -c "out=$('$<TARGET_FILE:grugsim>' run --scene '${PROJECT_SOURCE_DIR}/scenes/${scene}.glb' --kernel ${kernel} --grid 128 --width 64 --height 64 --out '${CMAKE_CURRENT_BINARY_DIR}/view_${scene}_${kernel}' 2>&1); s=$?; echo \"$out\"; test $s -eq 0 && echo \"$out\" | grep -qF '(view table camera)' && echo \"$out\" | grep -qE 'match with native reference +100.0000%'")
    set_tests_properties(grugsim_run.view_${scene}_${kernel} PROPERTIES
      LABELS quick TIMEOUT 120 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
  endforeach()
endforeach()

# The kd-tree builder's keys: a shallower tree changes the baseline's work; a bad value is an
# error naming the key (exit status 1 or 2, nothing traced).
set(KD_KEYS_OUT ${CMAKE_CURRENT_BINARY_DIR}/kd_keys)
add_test(NAME grugsim_run.kd_keys
  COMMAND sh -c "'$<TARGET_FILE:grugsim>' run --scene '${PROJECT_SOURCE_DIR}/scenes/utah_teapot.glb' --kernel kdtree --width 32 --height 32 --set kd.max_depth=4 --out '${KD_KEYS_OUT}' || exit 1; /usr/bin/python3 -c \"import json,sys; s=json.load(open(sys.argv[1])); sys.exit(0 if s['scene.kdtree_depth']['value'] == 4 else 1)\" '${KD_KEYS_OUT}/stats.json' || { echo 'kd.max_depth=4 did not give a depth-4 tree'; exit 1; }; out=$('$<TARGET_FILE:grugsim>' run --set kd.max_depth=61 --out '${KD_KEYS_OUT}_bad' 2>&1); s=$?; echo \"$out\"; test $s -ne 0 && echo \"$out\" | grep -qF \"config key 'kd.max_depth': expected -1 or 0..60, got 61\"")
set_tests_properties(grugsim_run.kd_keys PROPERTIES
  LABELS quick TIMEOUT 60 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

# The Morton cell order end to end: the builder fills, the driver configures and the unit
# hashes in that order; every ray still matches the reference (which hashes the same way).
add_test(NAME grugsim_run.morton_cell_order
  COMMAND sh -c "out=$('$<TARGET_FILE:grugsim>' run --scene '${PROJECT_SOURCE_DIR}/scenes/utah_teapot.glb' --grid 128 --width 64 --height 64 --set run.cell_order=morton --out '${CMAKE_CURRENT_BINARY_DIR}/morton' 2>&1); s=$?; echo \"$out\"; test $s -eq 0 && echo \"$out\" | grep -qE 'match with native reference +100.0000%' && grep -q '\"cell_order\": \"morton\"' '${CMAKE_CURRENT_BINARY_DIR}/morton/config.json'")
set_tests_properties(grugsim_run.morton_cell_order PROPERTIES
  LABELS quick TIMEOUT 60 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

# A flat scene with 20,000 exact copies of one of its triangles (issue #19, item 12): the copies
# are left out of both structures (each leaf small, the run takes about a second), the GrUG loop
# takes its step where every ray meets the box in one point, and every ray agrees with Embree
# (the copies by a tie) and with the reference.
foreach(kernel kdtree grug)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/coincident_${kernel})
  add_test(NAME grugsim_run.coincident_${kernel}
    COMMAND ${GRUG_EXPECT_RUN} 0
            "triangles +20002\\n.*agreement with Embree +100\\.0000% \\(0 disagree, [1-9][0-9]* ties\\)\\n *match with native reference +100\\.0000%"
            sh -c "mkdir -p '${out}' && /usr/bin/python3 '${PROJECT_SOURCE_DIR}/tests/cli/coincident_gltf.py' '${out}/coincident.gltf' 20000 && '$<TARGET_FILE:grugsim>' run --scene '${out}/coincident.gltf' --kernel ${kernel} --width 64 --height 64 --camera-pos 0.3,2,3 --camera-target 0,0,0 --out '${out}' && /usr/bin/python3 -c \"import json,sys; v=json.load(open(sys.argv[1]))['scene.triangles_duplicate']['value']; sys.exit(0 if v == 20000 else 'scene.triangles_duplicate is %s, not 20000' % v)\" '${out}/stats.json'")
  set_tests_properties(grugsim_run.coincident_${kernel} PROPERTIES
    LABELS quick TIMEOUT 60 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")
endforeach()

# The compiled-scene cache (run.scene_cache, docs/scene.md): a run on an empty cache builds and
# stores, the same run again loads and prints a hit, and both stats.json are identical apart
# from host times and the cache counters; both outputs carry the build's provenance. The second
# config.json (with its provenance object) is accepted again as --config.
set(CACHE_OUT ${CMAKE_CURRENT_BINARY_DIR}/scene_cache)
set(CACHE_RUN "'$<TARGET_FILE:grugsim>' run --scene '${PROJECT_SOURCE_DIR}/scenes/utah_teapot.glb' --grid 128 --width 32 --height 32 --scene-cache '${CACHE_OUT}/cache'")
add_test(NAME grugsim_run.scene_cache_hit
  COMMAND ${GRUG_EXPECT_RUN} 0
          "scene cache: miss, stored [^\\n]*\\.grugscene\\n.*scene cache: hit [^\\n]*\\.grugscene\\n.*compare_stats: identical apart from host times\\n.*scene cache: hit "
          sh -c "rm -rf '${CACHE_OUT}' && ${CACHE_RUN} --out '${CACHE_OUT}/a' && ${CACHE_RUN} --out '${CACHE_OUT}/b' && /usr/bin/python3 '${CMAKE_CURRENT_SOURCE_DIR}/compare_stats.py' '${CACHE_OUT}/a' '${CACHE_OUT}/b' && '$<TARGET_FILE:grugsim>' run --config '${CACHE_OUT}/b/config.json' --out '${CACHE_OUT}/c'")
set_tests_properties(grugsim_run.scene_cache_hit PROPERTIES
  LABELS quick TIMEOUT 60 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

# Two runs started at once on an empty cache folder both succeed (each stores its entry under a
# temporary name and renames it into place), and a third run hits.
set(CACHE_RACE ${CMAKE_CURRENT_BINARY_DIR}/scene_cache_race)
set(RACE_RUN "'$<TARGET_FILE:grugsim>' run --scene '${PROJECT_SOURCE_DIR}/scenes/utah_teapot.glb' --kernel kdtree --width 32 --height 32 --scene-cache '${CACHE_RACE}/cache'")
add_test(NAME grugsim_run.scene_cache_concurrent
  COMMAND ${GRUG_EXPECT_RUN} 0
          "third: scene cache: hit [^\\n]*\\.grugscene"
          sh -c "rm -rf '${CACHE_RACE}' && mkdir -p '${CACHE_RACE}' && { ${RACE_RUN} --out '${CACHE_RACE}/a' > '${CACHE_RACE}/a.log' 2>&1 & pa=$!; ${RACE_RUN} --out '${CACHE_RACE}/b' > '${CACHE_RACE}/b.log' 2>&1 & pb=$!; wait $pa; sa=$?; wait $pb; sb=$?; cat '${CACHE_RACE}/a.log' '${CACHE_RACE}/b.log'; test $sa -eq 0 && test $sb -eq 0; } && test $(ls '${CACHE_RACE}/cache' | wc -l) -eq 1 && out=$(${RACE_RUN} --out '${CACHE_RACE}/c') && echo \"$out\" | sed 's/^scene cache/third: &/'")
set_tests_properties(grugsim_run.scene_cache_concurrent PROPERTIES
  LABELS quick TIMEOUT 60 ENVIRONMENT "SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1")

# grugsim --version: the version, the git commit and the build type (tlm/build_info.h).
add_test(NAME grugsim.version
  COMMAND ${GRUG_EXPECT_RUN} 0 "^grugsim [0-9]+\\.[0-9]+\\.[0-9]+ \\(commit [0-9A-Za-z._/+-]+, [A-Za-z]+\\)$"
          $<TARGET_FILE:grugsim> --version)
set_tests_properties(grugsim.version PROPERTIES LABELS quick TIMEOUT 10)

grug_apply_timeouts()
