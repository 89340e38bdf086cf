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
