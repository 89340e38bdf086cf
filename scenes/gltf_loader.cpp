#include "scenes/gltf_loader.h"

#include "scenes/scene_error.h"
#include "tlm/log.h"

#include <fmt/format.h>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

namespace scene {

namespace {

constexpr const char* COMPONENT = "scene.gltf";

uint32_t read_u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

/// Checks the GLB container (header and chunk lengths) before tinygltf parses it.
void check_glb_container(const std::vector<uint8_t>& bytes, const std::string& name) {
  if (bytes.size() < 20)
    throw SceneError(fmt::format("{}: glb header: file is {} bytes, a glb needs at least 20", name,
                                 bytes.size()));
  const uint32_t version = read_u32(bytes.data() + 4);
  const uint32_t length = read_u32(bytes.data() + 8);
  if (version != 2)
    throw SceneError(
        fmt::format("{}: glb header.version: {} (only 2 is supported)", name, version));
  if (length > bytes.size())
    throw SceneError(fmt::format("{}: glb header.length: {} bytes but the file has {} (truncated?)",
                                 name, length, bytes.size()));
  uint64_t offset = 12;
  for (int chunk = 0; offset < length; ++chunk) {
    if (offset + 8 > length)
      throw SceneError(
          fmt::format("{}: glb chunk {}: header truncated at byte {}", name, chunk, offset));
    const uint32_t chunk_length = read_u32(bytes.data() + offset);
    const uint32_t chunk_type = read_u32(bytes.data() + offset + 4);
    if (chunk == 0 && chunk_type != 0x4E4F534Au)
      throw SceneError(
          fmt::format("{}: glb chunk 0.type: 0x{:08x}, expected JSON", name, chunk_type));
    if (offset + 8 + chunk_length > length)
      throw SceneError(fmt::format("{}: glb chunk {}.length: {} bytes past the end of the file",
                                   name, chunk, offset + 8 + chunk_length - length));
    if (chunk == 0 && chunk_length == 0)
      throw SceneError(fmt::format("{}: glb chunk 0.length: empty JSON chunk", name));
    offset += 8 + uint64_t{chunk_length};
  }
}

/// `text` with every byte outside printable ASCII written as \xNN, so that a message quoting
/// file contents never sends raw binary to a terminal.
std::string printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto u = static_cast<unsigned char>(ch);
    if ((u >= 0x20 && u < 0x7F) || u == '\n' || u == '\t')
      out += ch;
    else
      out += fmt::format("\\x{:02x}", u);
  }
  return out;
}

/// Refuses JSON that nests arrays and objects deeper than GltfLoader::MAX_JSON_DEPTH (counted
/// outside strings, escapes honoured): the parser recurses per level and would overflow the
/// stack. `what` names the JSON ("the JSON", "glb chunk 0 (JSON)").
void check_json_depth(const uint8_t* json, size_t size, const std::string& name, const char* what) {
  uint64_t depth = 0, deepest = 0, deepest_at = 0;
  bool in_string = false;
  for (size_t i = 0; i < size; ++i) {
    const uint8_t c = json[i];
    if (in_string) {
      if (c == '\\')
        ++i; // the escaped byte cannot end the string
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > deepest) {
        deepest = depth;
        deepest_at = i;
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  if (deepest > GltfLoader::MAX_JSON_DEPTH)
    throw SceneError(fmt::format("{}: {} nests arrays and objects {} levels deep (at byte {}); "
                                 "the limit is {}",
                                 name, what, deepest, deepest_at, GltfLoader::MAX_JSON_DEPTH));
}

bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true; // images are not needed for traversal
}

const char* mode_name(int mode) {
  switch (mode) {
  case TINYGLTF_MODE_POINTS:
    return "POINTS";
  case TINYGLTF_MODE_LINE:
    return "LINES";
  case TINYGLTF_MODE_LINE_LOOP:
    return "LINE_LOOP";
  case 3:
    return "LINE_STRIP";
  default:
    return "unknown";
  }
}

/// Walks a validated accessor: element i starts at `base + i * stride`.
struct AccessorView {
  const uint8_t* base = nullptr;
  uint64_t stride = 0;
  uint64_t count = 0;
  int component_type = 0;
};

class Reader {
public:
  Reader(const tinygltf::Model& model, const std::string& name) : m_model(model), m_name(name) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw SceneError(fmt::format("{}: {}: {}", m_name, field, what));
  }

  /// Validates accessor `index` (referenced from `from`) against its view and buffer.
  AccessorView view(int index, const std::string& from, bool positions) const {
    if (index < 0 || static_cast<size_t>(index) >= m_model.accessors.size())
      fail(from, fmt::format("accessor {} does not exist ({} accessors)", index,
                             m_model.accessors.size()));
    const tinygltf::Accessor& acc = m_model.accessors[index];
    const std::string field = fmt::format("accessors[{}]", index);
    if (acc.sparse.isSparse)
      fail(field + ".sparse", "sparse accessors are not supported");
    uint64_t components = 0;
    uint64_t component_bytes = 0;
    if (positions) {
      if (acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
        fail(field + ".componentType",
             fmt::format("{} for POSITION, expected 5126 (FLOAT)", acc.componentType));
      if (acc.type != TINYGLTF_TYPE_VEC3)
        fail(field + ".type", "POSITION must be VEC3");
      components = 3;
      component_bytes = 4;
    } else {
      switch (acc.componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        component_bytes = 1;
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        component_bytes = 2;
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        component_bytes = 4;
        break;
      default:
        fail(field + ".componentType",
             fmt::format("{} for indices, expected 5121, 5123 or 5125", acc.componentType));
      }
      if (acc.type != TINYGLTF_TYPE_SCALAR)
        fail(field + ".type", "indices must be SCALAR");
      components = 1;
    }
    const uint64_t element_bytes = components * component_bytes;
    if (acc.bufferView < 0 || static_cast<size_t>(acc.bufferView) >= m_model.bufferViews.size())
      fail(field + ".bufferView", fmt::format("buffer view {} does not exist ({} views)",
                                              acc.bufferView, m_model.bufferViews.size()));
    const tinygltf::BufferView& bv = m_model.bufferViews[acc.bufferView];
    const std::string bv_field = fmt::format("bufferViews[{}]", acc.bufferView);
    if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= m_model.buffers.size())
      fail(bv_field + ".buffer",
           fmt::format("buffer {} does not exist ({} buffers)", bv.buffer, m_model.buffers.size()));
    const uint64_t buffer_bytes = m_model.buffers[bv.buffer].data.size();
    const uint64_t bv_offset = bv.byteOffset;
    const uint64_t bv_length = bv.byteLength;
    if (bv_offset > buffer_bytes || bv_length > buffer_bytes - bv_offset)
      fail(bv_field + ".byteLength",
           fmt::format("bytes [{}, {}) lie outside buffer {} of {} bytes", bv_offset,
                       bv_offset + bv_length, bv.buffer, buffer_bytes));
    uint64_t stride = bv.byteStride == 0 ? element_bytes : bv.byteStride;
    if (stride < element_bytes || stride > 252)
      fail(bv_field + ".byteStride", fmt::format("{} for {}-byte elements (allowed: {}..252)",
                                                 stride, element_bytes, element_bytes));
    if (positions && stride % 4 != 0)
      fail(bv_field + ".byteStride", fmt::format("{} is not a multiple of 4", stride));
    const uint64_t acc_offset = acc.byteOffset;
    if (acc_offset % component_bytes != 0)
      fail(field + ".byteOffset", fmt::format("{} is not a multiple of the component size {}",
                                              acc_offset, component_bytes));
    const uint64_t count = acc.count;
    if (count > 0) {
      if (acc_offset > bv_length || count > bv_length)
        fail(field + ".count", fmt::format("{} elements at offset {} do not fit in {} ({} bytes)",
                                           count, acc_offset, bv_field, bv_length));
      const uint64_t needed = acc_offset + (count - 1) * stride + element_bytes;
      if (needed > bv_length)
        fail(field + ".count",
             fmt::format("{} elements of stride {} at offset {} need {} bytes, {} has {}", count,
                         stride, acc_offset, needed, bv_field, bv_length));
    }
    AccessorView v;
    v.base = m_model.buffers[bv.buffer].data.data() + bv_offset + acc_offset;
    v.stride = stride;
    v.count = count;
    v.component_type = acc.componentType;
    return v;
  }

  const tinygltf::Model& model() const { return m_model; }
  const std::string& name() const { return m_name; }

private:
  const tinygltf::Model& m_model;
  const std::string& m_name;
};

uint32_t read_index(const AccessorView& v, uint64_t i) {
  const uint8_t* p = v.base + i * v.stride;
  switch (v.component_type) {
  case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
    return *p;
  case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
    uint16_t x;
    std::memcpy(&x, p, 2);
    return x;
  }
  default: {
    uint32_t x;
    std::memcpy(&x, p, 4);
    return x;
  }
  }
}

glm::dmat4 local_matrix(const tinygltf::Node& node, const Reader& r, int index) {
  const std::string field = fmt::format("nodes[{}]", index);
  auto finite = [&](const std::vector<double>& v, const char* what) {
    for (double x : v)
      if (!std::isfinite(x))
        r.fail(field + "." + what, "non-finite value");
  };
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16)
      r.fail(field + ".matrix", fmt::format("{} values, expected 16", node.matrix.size()));
    finite(node.matrix, "matrix");
    glm::dmat4 m;
    for (int c = 0; c < 4; ++c)
      for (int row = 0; row < 4; ++row)
        m[c][row] = node.matrix[c * 4 + row]; // glTF matrices are column-major
    return m;
  }
  glm::dmat4 t(1.0), rot(1.0), s(1.0);
  if (!node.translation.empty()) {
    if (node.translation.size() != 3)
      r.fail(field + ".translation", fmt::format("{} values, expected 3", node.translation.size()));
    finite(node.translation, "translation");
    t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4)
      r.fail(field + ".rotation", fmt::format("{} values, expected 4", node.rotation.size()));
    finite(node.rotation, "rotation");
    glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double len = glm::length(q);
    if (!(len > 0.0))
      r.fail(field + ".rotation", "zero quaternion");
    rot = glm::mat4_cast(q / len);
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3)
      r.fail(field + ".scale", fmt::format("{} values, expected 3", node.scale.size()));
    finite(node.scale, "scale");
    s[0][0] = node.scale[0];
    s[1][1] = node.scale[1];
    s[2][2] = node.scale[2];
  }
  return t * rot * s;
}

void add_primitive(const Reader& r, int mesh_index, int prim_index, const glm::dmat4& world,
                   uint64_t max_triangles, Scene& out) {
  const tinygltf::Primitive& prim = r.model().meshes[mesh_index].primitives[prim_index];
  const std::string field = fmt::format("meshes[{}].primitives[{}]", mesh_index, prim_index);
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode >= 0 && mode <= 3) {
    vp::log_warning(COMPONENT, "{}: {}: mode {} ({}) skipped: only triangles are traced", r.name(),
                    field, mode, mode_name(mode));
    return;
  }
  if (mode > 6)
    r.fail(field + ".mode", fmt::format("{} is not a glTF primitive mode", mode));
  const auto pos_it = prim.attributes.find("POSITION");
  if (pos_it == prim.attributes.end())
    r.fail(field + ".attributes", "no POSITION attribute");
  const AccessorView pos =
      r.view(pos_it->second, field + ".attributes.POSITION", /*positions=*/true);
  if (pos.count > UINT32_MAX)
    r.fail(fmt::format("accessors[{}].count", pos_it->second), "too many vertices");

  // Vertices transformed once, checked finite.
  std::vector<glm::vec3> verts(pos.count);
  for (uint64_t i = 0; i < pos.count; ++i) {
    float xyz[3];
    std::memcpy(xyz, pos.base + i * pos.stride, 12);
    const glm::dvec4 w = world * glm::dvec4(xyz[0], xyz[1], xyz[2], 1.0);
    verts[i] = glm::vec3(static_cast<float>(w.x), static_cast<float>(w.y), static_cast<float>(w.z));
    if (!std::isfinite(verts[i].x) || !std::isfinite(verts[i].y) || !std::isfinite(verts[i].z))
      r.fail(fmt::format("accessors[{}]", pos_it->second),
             fmt::format("vertex {} is not finite (after the node transform)", i));
  }

  std::vector<uint32_t> indices;
  if (prim.indices >= 0) {
    const AccessorView idx = r.view(prim.indices, field + ".indices", /*positions=*/false);
    indices.resize(idx.count);
    for (uint64_t i = 0; i < idx.count; ++i) {
      indices[i] = read_index(idx, i);
      if (indices[i] >= pos.count)
        r.fail(fmt::format("accessors[{}]", prim.indices),
               fmt::format("index {} at element {} is out of range ({} vertices)", indices[i], i,
                           pos.count));
    }
  } else {
    indices.resize(pos.count);
    for (uint64_t i = 0; i < pos.count; ++i)
      indices[i] = static_cast<uint32_t>(i);
  }

  const size_t n = indices.size();
  const uint64_t adds = mode == TINYGLTF_MODE_TRIANGLES ? n / 3 : (n >= 3 ? n - 2 : 0);
  if (out.triangles.size() + adds > max_triangles)
    r.fail(field, fmt::format("the scene would have more than {} triangles", max_triangles));
  auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
    out.triangles.push_back(Triangle{verts[a], verts[b], verts[c]});
  };
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (n % 3 != 0)
      r.fail(field, fmt::format("TRIANGLES with {} indices, not a multiple of 3", n));
    for (size_t i = 0; i < n; i += 3)
      emit(indices[i], indices[i + 1], indices[i + 2]);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < n; ++i) // glTF: {v_i, v_i+(1+i%2), v_i+(2-i%2)}
      emit(indices[i], indices[i + 1 + i % 2], indices[i + 2 - i % 2]);
  } else { // TRIANGLE_FAN: {v_i+1, v_i+2, v_0}
    for (size_t i = 0; i + 2 < n; ++i)
      emit(indices[i + 1], indices[i + 2], indices[0]);
  }
}

Scene convert(const tinygltf::Model& model, const std::string& name, uint64_t max_triangles) {
  Reader r(model, name);
  Scene out;
  out.source = name;
  if (model.scenes.empty())
    r.fail("scenes", "the file has no scene");
  int scene_index = model.defaultScene < 0 ? 0 : model.defaultScene;
  if (static_cast<size_t>(scene_index) >= model.scenes.size())
    r.fail("scene", fmt::format("{} does not exist ({} scenes)", scene_index, model.scenes.size()));

  std::vector<uint8_t> visited(model.nodes.size(), 0);
  struct Item {
    int node;
    glm::dmat4 parent;
    std::string from;
  };
  std::vector<Item> stack;
  const auto& roots = model.scenes[scene_index].nodes;
  for (size_t i = roots.size(); i-- > 0;)
    stack.push_back(
        {roots[i], glm::dmat4(1.0), fmt::format("scenes[{}].nodes[{}]", scene_index, i)});
  while (!stack.empty()) {
    Item item = std::move(stack.back());
    stack.pop_back();
    if (item.node < 0 || static_cast<size_t>(item.node) >= model.nodes.size())
      r.fail(item.from,
             fmt::format("node {} does not exist ({} nodes)", item.node, model.nodes.size()));
    if (visited[item.node])
      r.fail(item.from, fmt::format("node {} is reached twice (cycle or shared node: the node "
                                    "graph must be a forest)",
                                    item.node));
    visited[item.node] = 1;
    const tinygltf::Node& node = model.nodes[item.node];
    const glm::dmat4 world = item.parent * local_matrix(node, r, item.node);
    if (node.mesh >= 0) {
      if (static_cast<size_t>(node.mesh) >= model.meshes.size())
        r.fail(fmt::format("nodes[{}].mesh", item.node),
               fmt::format("mesh {} does not exist ({} meshes)", node.mesh, model.meshes.size()));
      for (size_t p = 0; p < model.meshes[node.mesh].primitives.size(); ++p)
        add_primitive(r, node.mesh, static_cast<int>(p), world, max_triangles, out);
    }
    if (node.camera >= 0 && !out.camera) {
      if (static_cast<size_t>(node.camera) >= model.cameras.size())
        r.fail(fmt::format("nodes[{}].camera", item.node),
               fmt::format("camera {} does not exist", node.camera));
      const tinygltf::Camera& cam = model.cameras[node.camera];
      if (cam.type == "perspective") {
        const double yfov = cam.perspective.yfov;
        if (!(yfov > 0.0 && yfov < 3.1))
          r.fail(fmt::format("cameras[{}].perspective.yfov", node.camera),
                 fmt::format("{} rad is not a usable field of view", yfov));
        CameraSpec spec;
        const glm::dvec4 eye = world * glm::dvec4(0, 0, 0, 1);
        const glm::dvec4 fwd = world * glm::dvec4(0, 0, -1, 0);
        const glm::dvec4 up = world * glm::dvec4(0, 1, 0, 0);
        spec.position = glm::vec3(eye);
        spec.target = glm::vec3(glm::dvec3(eye) + glm::dvec3(fwd));
        spec.up = glm::vec3(up);
        spec.yfov_deg = static_cast<float>(yfov * 180.0 / 3.14159265358979323846);
        out.camera = spec;
      } else {
        vp::log_warning(COMPONENT, "{}: cameras[{}]: type '{}' ignored (only perspective)", name,
                        node.camera, cam.type);
      }
    }
    for (size_t c = node.children.size(); c-- > 0;)
      stack.push_back(
          {node.children[c], world, fmt::format("nodes[{}].children[{}]", item.node, c)});
  }
  return out;
}

} // namespace

Scene GltfLoader::load_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in)
    throw SceneError(fmt::format("{}: cannot open the file", path));
  const std::streamoff size = in.tellg();
  if (size < 0 || static_cast<uint64_t>(size) > MAX_FILE_BYTES)
    throw SceneError(fmt::format("{}: file size {} is over the limit of {} bytes", path,
                                 static_cast<long long>(size), MAX_FILE_BYTES));
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size))
    throw SceneError(fmt::format("{}: read failed", path));
  std::string base_dir = ".";
  const size_t slash = path.find_last_of('/');
  if (slash != std::string::npos)
    base_dir = path.substr(0, slash);
  return load_memory(bytes, path, base_dir);
}

Scene GltfLoader::load_memory(const std::vector<uint8_t>& bytes, const std::string& name,
                              const std::string& base_dir, uint64_t max_triangles) {
  if (bytes.size() > MAX_FILE_BYTES || bytes.size() > UINT32_MAX)
    throw SceneError(fmt::format("{}: {} bytes is over the limit", name, bytes.size()));
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skip_image, nullptr);
  if (base_dir.empty()) {
    // No file system: external URIs are refused, data URIs still work.
    tinygltf::FsCallbacks fs{};
    fs.FileExists = [](const std::string&, void*) { return false; };
    fs.ExpandFilePath = [](const std::string& p, void*) { return p; };
    fs.ReadWholeFile = [](std::vector<unsigned char>*, std::string* err, const std::string& p,
                          void*) {
      if (err)
        *err = "external file '" + p + "' refused";
      return false;
    };
    fs.WriteWholeFile = [](std::string*, const std::string&, const std::vector<unsigned char>&,
                           void*) { return false; };
    fs.user_data = nullptr;
    loader.SetFsCallbacks(fs);
  }
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  if (bytes.empty())
    throw SceneError(fmt::format("{}: the file is empty", name));
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (!binary) {
    // glTF JSON starts with '{' (after white space and an optional UTF-8 byte order mark).
    size_t first = bytes.size() >= 3 && std::memcmp(bytes.data(), "\xEF\xBB\xBF", 3) == 0 ? 3 : 0;
    while (first < bytes.size() && (bytes[first] == ' ' || bytes[first] == '\t' ||
                                    bytes[first] == '\r' || bytes[first] == '\n'))
      ++first;
    if (first == bytes.size() || bytes[first] != '{')
      throw SceneError(fmt::format(
          "{}: neither a glb (it does not start with the magic 'glTF') nor glTF JSON (it does "
          "not start with '{{'); first bytes: {}",
          name,
          printable(
              std::string(bytes.begin(), bytes.begin() + std::min<size_t>(bytes.size(), 16)))));
  }
  if (binary) {
    check_glb_container(bytes, name);
    const size_t json_bytes = std::min<size_t>(read_u32(bytes.data() + 12), bytes.size() - 20);
    check_json_depth(bytes.data() + 20, json_bytes, name, "glb chunk 0 (JSON)");
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                     static_cast<unsigned>(bytes.size()), base_dir);
  } else {
    check_json_depth(bytes.data(), bytes.size(), name, "the JSON");
    ok =
        loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                   static_cast<unsigned>(bytes.size()), base_dir);
  }
  if (!warn.empty())
    vp::log_warning(COMPONENT, "{}: {}", name, printable(warn));
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r'))
      err.pop_back();
    throw SceneError(
        fmt::format("{}: glTF parse error: {}", name, err.empty() ? "unknown" : printable(err)));
  }
  return convert(model, name, max_triangles);
}

} // namespace scene
