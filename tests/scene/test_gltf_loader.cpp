/// glTF loader: formats, primitive modes, index types, transforms, cameras and the error
/// paths of malformed, truncated and corrupted files.

#include "scenes/gltf_loader.h"
#include "scenes/scene_error.h"
#include "tests/scene/glb_builder.h"
#include "tlm/log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

using scene::GltfLoader;
using scene::SceneError;
using scene_test::GlbBuilder;

namespace {

scene::Scene load(const std::vector<uint8_t>& bytes) {
  return GltfLoader::load_memory(bytes, "test.glb", "");
}

std::string error_of(const std::vector<uint8_t>& bytes) {
  try {
    load(bytes);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

void expect_vec(const glm::vec3& v, float x, float y, float z) {
  EXPECT_NEAR(v.x, x, 1e-5f);
  EXPECT_NEAR(v.y, y, 1e-5f);
  EXPECT_NEAR(v.z, z, 1e-5f);
}

} // namespace

TEST(GltfLoader, LoadsGlbQuad) {
  const scene::Scene s = load(scene_test::quad_scene().glb());
  ASSERT_EQ(s.triangles.size(), 2u);
  expect_vec(s.triangles[0][1], 1, 0, 0);
  expect_vec(s.triangles[1][2], 0, 1, 0);
  EXPECT_FALSE(s.camera.has_value());
}

TEST(GltfLoader, LoadsGltfWithDataUriBuffer) {
  const scene::Scene s =
      GltfLoader::load_memory(scene_test::quad_scene().gltf_data_uri(), "test.gltf", "");
  ASSERT_EQ(s.triangles.size(), 2u);
  expect_vec(s.triangles[1][1], 1, 1, 0);
}

TEST(GltfLoader, LoadsGltfWithExternalBuffer) {
  GlbBuilder b = scene_test::quad_scene();
  const std::vector<uint8_t> glb = b.glb();
  // The binary chunk of the glb is the buffer; write it as quad.bin beside quad.gltf.
  const uint32_t json_len = glb[12] | glb[13] << 8 | glb[14] << 16 | glb[15] << 24;
  const size_t bin_at = 20 + json_len + 8;
  const std::filesystem::path dir =
      std::filesystem::path(GRUG_BINARY_DIR) / "tests" / "scene" / "external";
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "quad.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(glb.data() + bin_at),
               static_cast<std::streamsize>(glb.size() - bin_at));
    nlohmann::json j = b.json();
    j["buffers"][0]["uri"] = "quad.bin";
    std::ofstream(dir / "quad.gltf") << j.dump();
  }
  const scene::Scene s = GltfLoader::load_file((dir / "quad.gltf").string());
  ASSERT_EQ(s.triangles.size(), 2u);
  expect_vec(s.triangles[0][2], 1, 1, 0);
  // Without a base directory the external URI is refused with a clear error.
  std::ifstream in(dir / "quad.gltf");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THROW(
      GltfLoader::load_memory(std::vector<uint8_t>(text.begin(), text.end()), "quad.gltf", ""),
      SceneError);
}

TEST(GltfLoader, EveryIndexTypeAndNonIndexed) {
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (int ct : {5121, 5123, 5125, -1}) {
    GlbBuilder b;
    const int p = b.add_positions(pos);
    int idx = -1;
    if (ct == 5121)
      idx = b.add_accessor(b.add_view(std::vector<uint8_t>{2, 1, 0, 0}), ct, 3, "SCALAR");
    else if (ct == 5123)
      idx = b.add_accessor(b.add_view(std::vector<uint16_t>{2, 1, 0, 0}), ct, 3, "SCALAR");
    else if (ct == 5125)
      idx = b.add_accessor(b.add_view(std::vector<uint32_t>{2, 1, 0}), ct, 3, "SCALAR");
    b.add_node({{"mesh", b.add_mesh(p, idx)}});
    b.set_scene_roots({0});
    const scene::Scene s = load(b.glb());
    ASSERT_EQ(s.triangles.size(), 1u) << ct;
    if (ct < 0)
      expect_vec(s.triangles[0][0], 0, 0, 0);
    else
      expect_vec(s.triangles[0][0], 0, 1, 0);
  }
}

TEST(GltfLoader, StripAndFanAreTriangulated) {
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0};
  {
    GlbBuilder b;
    b.add_node({{"mesh", b.add_mesh(b.add_positions(pos), -1, 5)}});
    b.set_scene_roots({0});
    const scene::Scene s = load(b.glb());
    ASSERT_EQ(s.triangles.size(), 3u);
    // glTF strip order {v_i, v_i+(1+i%2), v_i+(2-i%2)}: the second triangle is {v1, v3, v2}.
    expect_vec(s.triangles[1][0], 1, 0, 0);
    expect_vec(s.triangles[1][1], 1, 1, 0);
    expect_vec(s.triangles[1][2], 0, 1, 0);
  }
  {
    GlbBuilder b;
    b.add_node({{"mesh", b.add_mesh(b.add_positions(pos), -1, 6)}});
    b.set_scene_roots({0});
    const scene::Scene s = load(b.glb());
    ASSERT_EQ(s.triangles.size(), 3u);
    expect_vec(s.triangles[2][0], 1, 1, 0); // {v3, v4, v0}
    expect_vec(s.triangles[2][2], 0, 0, 0);
  }
}

TEST(GltfLoader, OtherModesAreSkippedWithAWarning) {
  GlbBuilder b;
  const int p = b.add_positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  b.json()["meshes"].push_back({{"primitives",
                                 {{{"attributes", {{"POSITION", p}}}, {"mode", 1}},
                                  {{"attributes", {{"POSITION", p}}}, {"mode", 4}}}}});
  b.add_node({{"mesh", 0}});
  b.set_scene_roots({0});
  vp::Log::get().reset_counts();
  const scene::Scene s = load(b.glb());
  EXPECT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(vp::Log::get().count(vp::LogLevel::WARNING), 1u);
}

TEST(GltfLoader, NodeTransformsAndHierarchy) {
  GlbBuilder b;
  const int mesh = b.add_mesh(b.add_positions({0, 0, 0, 1, 0, 0, 0, 1, 0}), -1);
  // child: scale 2, rotate 90 deg about z; parent: translate (10, 0, 0); matrix node: translate y
  // by 5.
  const float h = std::sqrt(0.5f);
  const int child = b.add_node({{"mesh", mesh}, {"scale", {2, 2, 2}}, {"rotation", {0, 0, h, h}}});
  const int parent = b.add_node({{"translation", {10, 0, 0}}, {"children", {child}}});
  const int mat =
      b.add_node({{"mesh", mesh}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 5, 0, 1}}});
  b.set_scene_roots({parent, mat});
  const scene::Scene s = load(b.glb());
  ASSERT_EQ(s.triangles.size(), 2u);
  expect_vec(s.triangles[0][1], 10, 2, 0); // (1,0,0) -> scaled (2,0,0) -> rotated (0,2,0) -> +10 x
  expect_vec(s.triangles[0][2], 8, 0, 0);  // (0,1,0) -> (0,2,0) -> (-2,0,0) -> (8,0,0)
  expect_vec(s.triangles[1][1], 1, 5, 0);
}

TEST(GltfLoader, UsesPerspectiveCamera) {
  GlbBuilder b = scene_test::quad_scene();
  b.json()["cameras"] = {
      {{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}}}}};
  b.add_node({{"camera", 0}, {"translation", {0, 0, 5}}});
  b.set_scene_roots({0, 1});
  const scene::Scene s = load(b.glb());
  ASSERT_TRUE(s.camera.has_value());
  expect_vec(s.camera->position, 0, 0, 5);
  expect_vec(s.camera->target, 0, 0, 4);
  EXPECT_NEAR(s.camera->yfov_deg, 0.5f * 180.0f / 3.14159265f, 1e-3f);
}

TEST(GltfLoader, ErrorsNameTheField) {
  struct Case {
    const char* expect;
    std::function<void(nlohmann::json&)> edit;
  };
  const std::vector<Case> cases = {
      {"accessors[0].count",
       [](nlohmann::json& j) { j["accessors"][0]["count"] = 1000000000000ull; }},
      {"accessors[0].count", [](nlohmann::json& j) { j["accessors"][0]["byteOffset"] = 8; }},
      {"bufferViews[0].byteLength",
       [](nlohmann::json& j) { j["bufferViews"][0]["byteOffset"] = 4000; }},
      {"bufferViews[0].byteStride",
       [](nlohmann::json& j) { j["bufferViews"][0]["byteStride"] = 8; }},
      {"accessors[0].componentType",
       [](nlohmann::json& j) { j["accessors"][0]["componentType"] = 5123; }},
      {"accessors[1].componentType",
       [](nlohmann::json& j) { j["accessors"][1]["componentType"] = 5126; }},
      {"attributes.POSITION",
       [](nlohmann::json& j) { j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7; }},
      {"nodes[0].mesh", [](nlohmann::json& j) { j["nodes"][0]["mesh"] = 3; }},
      {"reached twice", [](nlohmann::json& j) { j["nodes"][0]["children"] = {0}; }},
      {"nodes[0].children[0]", [](nlohmann::json& j) { j["nodes"][0]["children"] = {5}; }},
      {"nodes[0].rotation",
       [](nlohmann::json& j) {
         j["nodes"][0]["rotation"] = {0, 0, 0, 0};
       }},
      {"meshes[0].primitives[0].mode",
       [](nlohmann::json& j) { j["meshes"][0]["primitives"][0]["mode"] = 9; }},
      {"scenes",
       [](nlohmann::json& j) {
         j.erase("scenes");
         j.erase("scene");
       }},
  };
  for (const Case& c : cases) {
    GlbBuilder b = scene_test::quad_scene();
    c.edit(b.json());
    const std::string err = error_of(b.glb());
    EXPECT_NE(err.find(c.expect), std::string::npos) << "expected '" << c.expect << "' in: " << err;
    EXPECT_NE(err.find("test.glb"), std::string::npos) << err;
  }
}

TEST(GltfLoader, IndexOutOfRangeIsAnError) {
  GlbBuilder b;
  const int p = b.add_positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const int idx = b.add_accessor(b.add_view(std::vector<uint16_t>{0, 1, 9, 0}), 5123, 3, "SCALAR");
  b.add_node({{"mesh", b.add_mesh(p, idx)}});
  b.set_scene_roots({0});
  const std::string err = error_of(b.glb());
  EXPECT_NE(err.find("accessors[1]: index 9 at element 2 is out of range (3 vertices)"),
            std::string::npos)
      << err;
}

TEST(GltfLoader, InstancingCannotMultiplyWithoutBound) {
  // One mesh of 1000 triangles instanced by 50 nodes, against a limit of 20000 triangles.
  GlbBuilder b;
  const int mesh = b.add_mesh(b.add_positions(std::vector<float>(1000 * 9, 0.0f)), -1);
  std::vector<int> roots;
  for (int i = 0; i < 50; ++i)
    roots.push_back(b.add_node({{"mesh", mesh}}));
  b.set_scene_roots(roots);
  try {
    GltfLoader::load_memory(b.glb(), "test.glb", "", 20000);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 20000 triangles"), std::string::npos)
        << e.what();
  }
}

TEST(GltfLoader, EveryTruncationIsAnError) {
  const std::vector<uint8_t> glb = scene_test::quad_scene().glb();
  for (size_t len = 0; len < glb.size(); ++len) {
    std::vector<uint8_t> cut(glb.begin(), glb.begin() + static_cast<std::ptrdiff_t>(len));
    EXPECT_THROW(load(cut), SceneError) << "length " << len;
  }
}

TEST(GltfLoader, CorruptedBytesNeverCrash) {
  const std::vector<uint8_t> glb = scene_test::quad_scene().glb();
  std::mt19937 rng(1234);
  int errors = 0, loaded = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<uint8_t> bad = glb;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e)
      bad[rng() % bad.size()] = static_cast<uint8_t>(rng());
    try {
      const scene::Scene s = load(bad);
      ++loaded;
      EXPECT_LE(s.triangles.size(), 64u);
    } catch (const SceneError&) {
      ++errors;
    }
  }
  EXPECT_EQ(errors + loaded, 400);
  EXPECT_GT(errors, 0);
}

/// The quad scene with `"extras": [[[...]]]` nested `depth` deep, as JSON text.
std::string deeply_nested_quad(GlbBuilder& b, size_t depth) {
  b.json()["extras"] = "NEST";
  std::string text = b.json_text();
  const size_t at = text.find("\"NEST\"");
  return text.replace(at, 6, std::string(depth, '[') + std::string(depth, ']'));
}

TEST(GltfLoader, DeepJsonNestingIsRefusedBeforeParsing) {
  // 30,000 levels (30,001 with the root object) overflowed the parser's stack (SIGSEGV); the limit
  // is checked first.
  for (const bool glb : {false, true}) {
    GlbBuilder b = scene_test::quad_scene();
    const std::string text = deeply_nested_quad(b, 30000);
    const std::vector<uint8_t> bytes =
        glb ? b.glb_with_json(text) : std::vector<uint8_t>(text.begin(), text.end());
    const std::string name = glb ? "deep.glb" : "deep.gltf";
    try {
      GltfLoader::load_memory(bytes, name, "");
      FAIL() << "expected a SceneError for " << name;
    } catch (const SceneError& e) {
      const std::string err = e.what();
      EXPECT_NE(err.find(name + ": "), std::string::npos) << err;
      EXPECT_NE(err.find("30001 levels deep"), std::string::npos) << err;
      EXPECT_NE(err.find("the limit is 128"), std::string::npos) << err;
    }
  }
  // At the limit the file loads; brackets inside strings do not count.
  GlbBuilder at_limit = scene_test::quad_scene();
  const std::string text = deeply_nested_quad(at_limit, GltfLoader::MAX_JSON_DEPTH - 1);
  EXPECT_EQ(GltfLoader::load_memory(at_limit.glb_with_json(text), "ok.glb", "").triangles.size(),
            2u);
  GlbBuilder strings = scene_test::quad_scene();
  strings.json()["extras"] = std::string(1000, '[') + "\"{";
  EXPECT_EQ(load(strings.glb()).triangles.size(), 2u);
}

TEST(GltfLoader, NotGltfAtAllIsNamedAndNeverPrintsRawBytes) {
  EXPECT_EQ(error_of({}), "test.glb: the file is empty");
  // Random bytes: neither the glb magic nor JSON; the message escapes what it quotes.
  const std::vector<uint8_t> junk = {0x7f, 'E', 'L', 'F', 0x01, 0x9b, 0x1b, '[', '2', 'J'};
  const std::string err = error_of(junk);
  EXPECT_NE(err.find("test.glb: neither a glb (it does not start with the magic 'glTF') nor glTF "
                     "JSON"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("\\x7fELF\\x01\\x9b\\x1b[2J"), std::string::npos) << err;
  for (const char c : err)
    EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "raw byte " << int(static_cast<unsigned char>(c));
  // A JSON parse error quoting binary bytes is escaped too.
  const std::string bad = "{\"asset\": \x01\xff\x1b}";
  const std::string perr = error_of(std::vector<uint8_t>(bad.begin(), bad.end()));
  EXPECT_NE(perr.find("glTF parse error"), std::string::npos) << perr;
  for (const char c : perr)
    EXPECT_TRUE((c >= 0x20 && c < 0x7f) || c == '\n')
        << "raw byte " << int(static_cast<unsigned char>(c)) << " in " << perr;
}

TEST(GltfLoader, MissingFileIsAnError) {
  EXPECT_THROW(GltfLoader::load_file("no/such/file.glb"), SceneError);
}
