# The frame end to end: `grugsim run` with the frame firmware on the SIMT cluster, checked
# against the native reference tracers and Embree (docs/frame.md).
grug_add_gtest(test_frame SOURCES test_frame.cpp LIBS grug_frame nlohmann_json::nlohmann_json fmt::fmt SYSTEMC)
add_dependencies(test_frame grugsim)
