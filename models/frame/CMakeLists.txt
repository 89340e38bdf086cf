# One frame on the platform: the job from scene file to checked answer (FrameJob), and the run
# itself (scene image + frame firmware, outputs read back; namespace frame). Shared by
# `grugsim run`, bench_frame and tests/frame.
add_library(grug_frame STATIC frame_job.cpp frame_run.cpp secondary.cpp)
# The secondary rays' arithmetic is the kernels' (firmware/include/secondary_rays.h), unfused.
target_compile_options(grug_frame PRIVATE -ffp-contract=off)
target_link_libraries(grug_frame PUBLIC grug_platform grug_scene PRIVATE grug_warnings fmt::fmt)
