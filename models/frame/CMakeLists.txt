# One frame on the platform: the job from scene file to checked answer (FrameJob), and the run
# itself (scene image + frame firmware, outputs read back; namespace frame). Shared by
# `grugsim run`, bench_frame and tests/frame.
add_library(grug_frame STATIC frame_job.cpp frame_run.cpp)
target_link_libraries(grug_frame PUBLIC grug_platform grug_scene PRIVATE grug_warnings fmt::fmt)
