# The frame firmware (docs/frame.md): the host program and the SIMT ray-tracing kernels in one
# image; `grugsim run` loads it with the scene's memory image.
grug_firmware_program(frame frame_host.c frame_kernels.c)
target_link_libraries(frame PRIVATE grug_drivers)
