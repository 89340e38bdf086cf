#pragma once
/// Builds small glTF files in memory for the loader tests: a JSON document plus one binary
/// buffer, as .glb bytes or as .gltf text with a data-URI buffer.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace scene_test {

class GlbBuilder {
public:
  /// Appends `count` values of T to the buffer (4-byte aligned) and returns a buffer view index.
  template <typename T>
  int add_view(const std::vector<T>& values) {
    while (m_bin.size() % 4)
      m_bin.push_back(0);
    const size_t offset = m_bin.size();
    m_bin.resize(offset + values.size() * sizeof(T));
    std::memcpy(m_bin.data() + offset, values.data(), values.size() * sizeof(T));
    m_json["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}});
    return static_cast<int>(m_json["bufferViews"].size()) - 1;
  }
  int add_accessor(int view, int component_type, size_t count, const std::string& type) {
    m_json["accessors"].push_back({{"bufferView", view},
                                   {"componentType", component_type},
                                   {"count", count},
                                   {"type", type}});
    return static_cast<int>(m_json["accessors"].size()) - 1;
  }
  int add_positions(const std::vector<float>& xyz) {
    return add_accessor(add_view(xyz), 5126, xyz.size() / 3, "VEC3");
  }
  /// A mesh with one primitive; indices < 0 for a non-indexed one.
  int add_mesh(int positions, int indices, int mode = 4) {
    nlohmann::json prim = {{"attributes", {{"POSITION", positions}}}, {"mode", mode}};
    if (indices >= 0)
      prim["indices"] = indices;
    m_json["meshes"].push_back({{"primitives", nlohmann::json::array({prim})}});
    return static_cast<int>(m_json["meshes"].size()) - 1;
  }
  int add_node(nlohmann::json node) {
    m_json["nodes"].push_back(std::move(node));
    return static_cast<int>(m_json["nodes"].size()) - 1;
  }
  void set_scene_roots(const std::vector<int>& roots) {
    m_json["scenes"] = nlohmann::json::array({{{"nodes", roots}}});
    m_json["scene"] = 0;
  }
  nlohmann::json& json() { return m_json; }

  std::vector<uint8_t> glb() { return glb_with_json(json_text()); }
  /// The JSON document as text (with its asset and buffer entries).
  std::string json_text() {
    finish();
    return m_json.dump();
  }
  /// A glb of JSON text `js` (e.g. json_text() edited) and this builder's buffer.
  std::vector<uint8_t> glb_with_json(std::string js) const {
    while (js.size() % 4)
      js.push_back(' ');
    std::vector<uint8_t> bin = m_bin;
    while (bin.size() % 4)
      bin.push_back(0);
    std::vector<uint8_t> out;
    auto u32 = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i)
        out.push_back(static_cast<uint8_t>(v >> (8 * i)));
    };
    const uint32_t total =
        static_cast<uint32_t>(12 + 8 + js.size() + (bin.empty() ? 0 : 8 + bin.size()));
    u32(0x46546C67u);
    u32(2);
    u32(total);
    u32(static_cast<uint32_t>(js.size()));
    u32(0x4E4F534Au);
    out.insert(out.end(), js.begin(), js.end());
    if (!bin.empty()) {
      u32(static_cast<uint32_t>(bin.size()));
      u32(0x004E4942u);
      out.insert(out.end(), bin.begin(), bin.end());
    }
    return out;
  }

  std::vector<uint8_t> gltf_data_uri() {
    finish();
    static const char* B64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string enc;
    for (size_t i = 0; i < m_bin.size(); i += 3) {
      uint32_t v = static_cast<uint32_t>(m_bin[i]) << 16;
      if (i + 1 < m_bin.size())
        v |= static_cast<uint32_t>(m_bin[i + 1]) << 8;
      if (i + 2 < m_bin.size())
        v |= m_bin[i + 2];
      enc += B64[(v >> 18) & 63];
      enc += B64[(v >> 12) & 63];
      enc += i + 1 < m_bin.size() ? B64[(v >> 6) & 63] : '=';
      enc += i + 2 < m_bin.size() ? B64[v & 63] : '=';
    }
    nlohmann::json j = m_json;
    j["buffers"][0]["uri"] = "data:application/octet-stream;base64," + enc;
    const std::string s = j.dump();
    return std::vector<uint8_t>(s.begin(), s.end());
  }

private:
  void finish() {
    m_json["asset"] = {{"version", "2.0"}};
    m_json["buffers"] = nlohmann::json::array({{{"byteLength", m_bin.size()}}});
  }
  nlohmann::json m_json = nlohmann::json::object();
  std::vector<uint8_t> m_bin;
};

/// A unit quad (two triangles) in z = 0, indexed with u32 indices, one node.
inline GlbBuilder quad_scene() {
  GlbBuilder b;
  const int pos = b.add_positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
  const int idx =
      b.add_accessor(b.add_view(std::vector<uint32_t>{0, 1, 2, 0, 2, 3}), 5125, 6, "SCALAR");
  b.add_node({{"mesh", b.add_mesh(pos, idx)}});
  b.set_scene_roots({0});
  return b;
}

} // namespace scene_test
