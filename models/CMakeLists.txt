# Hardware models, one folder per block, and the simulator's command-line entry; grug_core
# first, the GrUG arithmetic the unit and the scene compiler share.
add_subdirectory(grug_core)
add_subdirectory(grug)
add_subdirectory(cpu)
add_subdirectory(host)
add_subdirectory(simt)
add_subdirectory(platform)
add_subdirectory(frame)
add_subdirectory(cli)
