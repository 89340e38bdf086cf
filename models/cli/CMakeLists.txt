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
target_link_libraries(grugsim PRIVATE grug_platform ${CMAKE_DL_LIBS})
# grugsim sits at the top of the build folder, beside firmware/.
set_target_properties(grugsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The image writers (png_writer.h): OpenImageIO in a module that grugsim loads with dlopen on a
# thread of its own, beside the executable in the build folder and in lib/grugsim installed.
include(GNUInstallDirs)
add_library(grug_image_io MODULE image_module.cpp)
target_link_libraries(grug_image_io PRIVATE PkgConfig::GRUG_OIIO grug_warnings)
set_target_properties(grug_image_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
                                               CXX_VISIBILITY_PRESET hidden)
add_dependencies(grugsim grug_image_io)
file(RELATIVE_PATH GRUG_IMAGE_IO_DIR ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/grugsim)
target_compile_definitions(grugsim PRIVATE GRUG_IMAGE_IO_DIR="${GRUG_IMAGE_IO_DIR}")
if(TARGET firmware)
  add_dependencies(grugsim firmware)
endif()
# The built-in default scene of `grugsim run`, beside the executable.
configure_file(${PROJECT_SOURCE_DIR}/scenes/stanford_bunny.glb
               ${PROJECT_BINARY_DIR}/scenes/stanford_bunny.glb COPYONLY)
# The per-scene default views (run.views), beside the executable.
configure_file(${PROJECT_SOURCE_DIR}/scenes/views.json ${PROJECT_BINARY_DIR}/scenes/views.json
               COPYONLY)
