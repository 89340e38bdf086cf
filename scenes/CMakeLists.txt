# Scene compiler (namespace scene): glTF loading, normalisation, kd-tree, BVH and GrUG builders,
# memory image, native reference tracers and the Embree reference.
add_library(grug_scene STATIC
  agreement.cpp
  bvh_builder.cpp
  bvh_tracer.cpp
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
  scene_cache.cpp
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
# the firmware's headers (grug_traverse.h, kd_traverse.h, bvh_traverse.h, wald_intersect.h).
target_compile_options(grug_scene PRIVATE -ffp-contract=off)

# libFuzzer target for the loader (fuzz preset: clang, GRUG_BUILD_FUZZERS=ON), with the
# loader, the log it writes to and tinygltf's parser (tiny_gltf_impl.cpp, instead of the
# prebuilt TinyGLTF::TinyGLTF) compiled in.
if(GRUG_BUILD_FUZZERS)
  grug_add_fuzzer(fuzz_gltf_loader
    SOURCES fuzz/fuzz_gltf_loader.cpp fuzz/tiny_gltf_impl.cpp gltf_loader.cpp scene.cpp
            ${PROJECT_SOURCE_DIR}/tlm/log.cpp
    DEFINITIONS TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE
    LIBS glm::glm fmt::fmt nlohmann_json::nlohmann_json
    CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/gltf)
endif()
