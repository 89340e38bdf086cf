# Scene compiler (namespace scene): glTF loading, normalisation, kd-tree and GrUG builders,
# memory image, native reference tracers and the Embree reference.
add_library(grug_scene STATIC
  agreement.cpp
  camera.cpp
  embree_tracer.cpp
  gltf_loader.cpp
  grug_builder.cpp
  grug_tracer.cpp
  kd_builder.cpp
  kd_tracer.cpp
  memory_image.cpp
  normaliser.cpp
  scene.cpp
  scene_compiler.cpp
  view_table.cpp
  wald_triangle.cpp
)
target_include_directories(grug_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(grug_scene
  PUBLIC grug_tlm grug_core TinyGLTF::TinyGLTF embree glm::glm fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE grug_warnings)
# The reference tracers must compute exactly what the firmware computes: no fused
# multiply-add anywhere in this library (see docs/scene.md); the per-ray arithmetic itself is
# the firmware's headers (grug_traverse.h, kd_traverse.h, wald_intersect.h).
target_compile_options(grug_scene PRIVATE -ffp-contract=off)

# libFuzzer target for the loader (fuzz preset: clang, GRUG_BUILD_FUZZERS=ON).
if(GRUG_BUILD_FUZZERS)
  # The loader (and the log it writes to) is compiled into the target itself so that it is
  # instrumented too. grug_warnings is GCC-flavoured (-Wshadow=local), so clang gets its own.
  add_executable(fuzz_gltf_loader fuzz/fuzz_gltf_loader.cpp gltf_loader.cpp scene.cpp
                                ${PROJECT_SOURCE_DIR}/tlm/log.cpp)
  target_include_directories(fuzz_gltf_loader PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(fuzz_gltf_loader PRIVATE -fsanitize=fuzzer,address,undefined -Wall -Wextra -Werror)
  target_link_options(fuzz_gltf_loader PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_gltf_loader PRIVATE TinyGLTF::TinyGLTF glm::glm fmt::fmt)
endif()
