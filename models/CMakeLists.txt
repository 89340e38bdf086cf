# Hardware models, one folder per block, and the simulator's command-line entry.
add_subdirectory(grug)
add_subdirectory(cpu)
add_subdirectory(host)
add_subdirectory(simt)
add_subdirectory(platform)
add_subdirectory(frame)
add_subdirectory(cli)
