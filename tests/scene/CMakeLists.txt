grug_add_gtest(test_scene_loader SOURCES test_gltf_loader.cpp LIBS grug_scene SYSTEMC)
grug_add_gtest(test_scene_builders SOURCES test_builders.cpp layout_check.c LIBS grug_scene SYSTEMC)
grug_add_gtest(test_scene_tracers SOURCES test_tracers.cpp LIBS grug_scene SYSTEMC)
