# grugsim: the simulator's command-line entry. Each subcommand lives in its own cmd_*.cpp.
add_executable(grugsim
  main.cpp
  camera_options.cpp
  cmd_config.cpp
  cmd_run.cpp
  cmd_scene.cpp
  cmd_elf.cpp
  cmd_kernel.cpp
  memory_options.cpp
  data_file.cpp
  heatmap.cpp
  png_writer.cpp
)
target_link_libraries(grugsim PRIVATE grug_tlm grug_build_info CLI11::CLI11 fmt::fmt grug_warnings)
target_link_libraries(grugsim PRIVATE grug_scene grug_frame)
target_link_libraries(grugsim PRIVATE grug_platform PkgConfig::GRUG_OIIO)
# grugsim sits at the top of the build folder, beside firmware/.
set_target_properties(grugsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
if(TARGET firmware)
  add_dependencies(grugsim firmware)
endif()
# The built-in default scene of `grugsim run`, beside the executable.
configure_file(${PROJECT_SOURCE_DIR}/scenes/stanford_bunny.glb
               ${PROJECT_BINARY_DIR}/scenes/stanford_bunny.glb COPYONLY)
# The per-scene default views (run.views), beside the executable.
configure_file(${PROJECT_SOURCE_DIR}/scenes/views.json ${PROJECT_BINARY_DIR}/scenes/views.json
               COPYONLY)
