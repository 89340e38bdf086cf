# Hardware models, one folder per block, and the simulator's command-line entry.
add_subdirectory(grug)
add_subdirectory(platform)
add_subdirectory(cli)
