# One frame on the platform: scene image + frame firmware, run, outputs read back (namespace
# frame). Shared by `grugsim run`, bench_frame and tests/frame.
add_library(grug_frame STATIC frame_run.cpp)
target_link_libraries(grug_frame PUBLIC grug_platform grug_scene PRIVATE grug_warnings fmt::fmt)
