/// tinygltf's implementation, compiled into the fuzz target so that the parser is
/// instrumented too (Debian's libtinygltf is an uninstrumented shared library). Only the fuzz
/// build compiles this file; the normal build links the prebuilt library.
/// The loader skips images (scene::GltfLoader sets its own image callback), so no stb is
/// needed. TINYGLTF_NO_STB_IMAGE(_WRITE) change tinygltf::TinyGLTF's member initialisers:
/// the target defines them for every file (one definition of the class), not this file alone.

#if !defined(TINYGLTF_NO_STB_IMAGE) || !defined(TINYGLTF_NO_STB_IMAGE_WRITE)
#error "define TINYGLTF_NO_STB_IMAGE and TINYGLTF_NO_STB_IMAGE_WRITE for the whole target"
#endif
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
