#include "scenes/scene_cache.h"

#include "scenes/scene_error.h"
#include "tlm/log.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace scene {

namespace {

constexpr const char* COMPONENT = "scene.cache";

// Entry file: MAGIC, FORMAT_VERSION (u32), flags (u32), key.lo, key.hi (u64), then the fields
// in the order of write_entry(), each as its size in bytes (u64), the XXH64 of its bytes
// (FIELD_SEED, u64) and the bytes. The file ends right after the last field. Host byte order:
// the executable's bytes are in the key, so an entry is only ever read by the build (and so
// the machine kind) that wrote it.
constexpr char MAGIC[8] = {'G', 'R', 'U', 'G', 'S', 'C', 'N', 'C'};
constexpr uint32_t FLAG_GRUG = 1;
constexpr uint64_t FIELD_SEED = 0x5eed'f1e1'd000'0001ull;
constexpr uint64_t KEY_SEED_LO = 0x9e37'79b9'7f4a'7c15ull;
constexpr uint64_t KEY_SEED_HI = 0xd1b5'4a32'd192'ed03ull;
constexpr const char* SUFFIX = ".grugscene";

constexpr uint64_t P1 = 0x9E3779B185EBCA87ull;
constexpr uint64_t P2 = 0xC2B2AE3D27D4EB4Full;
constexpr uint64_t P3 = 0x165667B19E3779F9ull;
constexpr uint64_t P4 = 0x85EBCA77C2B2AE63ull;
constexpr uint64_t P5 = 0x27D4EB2F165667C5ull;

uint64_t rotl(uint64_t x, int r) {
  return (x << r) | (x >> (64 - r));
}
uint64_t read64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
uint32_t read32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
uint64_t round64(uint64_t acc, uint64_t input) {
  acc += input * P2;
  acc = rotl(acc, 31);
  return acc * P1;
}
uint64_t merge_round(uint64_t acc, uint64_t val) {
  acc ^= round64(0, val);
  return acc * P1 + P4;
}

/// An entry that is not what it should be; the message says how.
class BadEntry : public std::runtime_error {
public:
  using runtime_error::runtime_error;
};

bool read_whole_file(const std::string& path, std::vector<uint8_t>& out) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in)
    return false;
  const std::streamoff size = in.tellg();
  if (size < 0)
    return false;
  out.resize(static_cast<size_t>(size));
  in.seekg(0);
  return static_cast<bool>(in.read(reinterpret_cast<char*>(out.data()), size));
}

/// The external files ("uri" not a data: URI) of a glTF's buffers, percent-decoded; none when
/// the JSON does not parse (the loader then reports the file).
std::vector<std::string> external_buffers(const std::vector<uint8_t>& bytes) {
  const uint8_t* begin = bytes.data();
  const uint8_t* end = bytes.data() + bytes.size();
  if (bytes.size() >= 20 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
    const size_t json_bytes = std::min<size_t>(read32(bytes.data() + 12), bytes.size() - 20);
    begin = bytes.data() + 20;
    end = begin + json_bytes;
  }
  const nlohmann::json j = nlohmann::json::parse(begin, end, nullptr, false);
  std::vector<std::string> out;
  if (j.is_discarded() || !j.is_object() || !j.contains("buffers") || !j["buffers"].is_array())
    return out;
  for (const auto& b : j["buffers"]) {
    if (!b.is_object() || !b.contains("uri") || !b["uri"].is_string())
      continue;
    const std::string uri = b["uri"].get<std::string>();
    if (uri.rfind("data:", 0) == 0)
      continue;
    std::string decoded;
    for (size_t i = 0; i < uri.size(); ++i) {
      if (uri[i] == '%' && i + 2 < uri.size() &&
          std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
          std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
        decoded += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
        i += 2;
      } else {
        decoded += uri[i];
      }
    }
    out.push_back(decoded);
  }
  return out;
}

/// Appends bytes to the key material.
class Material {
public:
  template <typename T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    m_bytes.insert(m_bytes.end(), p, p + sizeof v);
  }
  /// A blob by its size and two-lane digest.
  void blob(const std::vector<uint8_t>& b) {
    pod(static_cast<uint64_t>(b.size()));
    pod(xxh64(b.data(), b.size(), KEY_SEED_LO));
    pod(xxh64(b.data(), b.size(), KEY_SEED_HI));
  }
  void text(const std::string& s) {
    pod(static_cast<uint64_t>(s.size()));
    m_bytes.insert(m_bytes.end(), s.begin(), s.end());
  }
  SceneCacheKey key() const {
    return {xxh64(m_bytes.data(), m_bytes.size(), KEY_SEED_LO),
            xxh64(m_bytes.data(), m_bytes.size(), KEY_SEED_HI)};
  }

private:
  std::vector<uint8_t> m_bytes;
};

/// The running executable's size and digest (its bytes are read once per process).
const std::vector<uint8_t>& executable_digest() {
  static std::once_flag once;
  static std::vector<uint8_t> digest;
  std::call_once(once, [] {
    std::vector<uint8_t> exe;
    if (!read_whole_file("/proc/self/exe", exe))
      throw SceneError("scene cache: cannot read the executable /proc/self/exe for the key");
    Material m;
    m.blob(exe);
    SceneCacheKey k = m.key();
    digest.resize(2 * sizeof(uint64_t));
    std::memcpy(digest.data(), &k.lo, sizeof k.lo);
    std::memcpy(digest.data() + sizeof k.lo, &k.hi, sizeof k.hi);
  });
  return digest;
}

/// Writes fields to an open file; ok() false once any write failed.
class EntryWriter {
public:
  explicit EntryWriter(std::FILE* f) : m_f(f) {}
  void raw(const void* p, size_t n) {
    if (n && std::fwrite(p, 1, n, m_f) != n)
      m_ok = false;
  }
  void field(const void* p, size_t n) {
    const uint64_t size = n;
    const uint64_t hash = xxh64(p, n, FIELD_SEED);
    raw(&size, sizeof size);
    raw(&hash, sizeof hash);
    raw(p, n);
  }
  template <typename T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    field(&v, sizeof v);
  }
  template <typename T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    field(v.data(), v.size() * sizeof(T));
  }
  void text(const std::string& s) { field(s.data(), s.size()); }
  bool ok() const { return m_ok; }

private:
  std::FILE* m_f;
  bool m_ok = true;
};

/// Reads fields from an open file of `size` bytes; every shortfall, size or digest mismatch
/// throws BadEntry.
class EntryReader {
public:
  EntryReader(std::FILE* f, uint64_t size) : m_f(f), m_left(size) {}
  void raw(void* p, size_t n, const char* what) {
    if (n > m_left)
      throw BadEntry(fmt::format("truncated in {}", what));
    if (n && std::fread(p, 1, n, m_f) != n)
      throw BadEntry(fmt::format("read failed in {}", what));
    m_left -= n;
  }
  /// Reads a field's header; returns its size (at most what is left), sets `hash`.
  uint64_t header(uint64_t& hash) {
    uint64_t size = 0;
    ++m_field;
    raw(&size, sizeof size, "a field header");
    raw(&hash, sizeof hash, "a field header");
    if (size > m_left)
      throw BadEntry(fmt::format("field {} claims {} bytes, {} left", m_field, size, m_left));
    return size;
  }
  void check(const void* p, size_t n, uint64_t hash) const {
    if (xxh64(p, n, FIELD_SEED) != hash)
      throw BadEntry(fmt::format("field {}: digest mismatch", m_field));
  }
  void field(void* p, size_t n) {
    uint64_t hash = 0;
    const uint64_t size = header(hash);
    if (size != n)
      throw BadEntry(fmt::format("field {}: {} bytes, expected {}", m_field, size, n));
    raw(p, n, "a field");
    check(p, n, hash);
  }
  template <typename T>
  void pod(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    field(&v, sizeof v);
  }
  template <typename T>
  void vec(std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    uint64_t hash = 0;
    const uint64_t size = header(hash);
    if (size % sizeof(T) != 0)
      throw BadEntry(fmt::format("field {}: {} bytes, not a whole number of {}-byte elements",
                                 m_field, size, sizeof(T)));
    v.resize(static_cast<size_t>(size / sizeof(T)));
    raw(v.data(), static_cast<size_t>(size), "a field");
    check(v.data(), static_cast<size_t>(size), hash);
  }
  void text(std::string& s) {
    std::vector<char> chars;
    vec(chars);
    s.assign(chars.begin(), chars.end());
  }
  uint64_t left() const { return m_left; }

private:
  std::FILE* m_f;
  uint64_t m_left;
  uint32_t m_field = 0;
};

void write_vec3(EntryWriter& w, const glm::vec3& v) {
  const float f[3] = {v.x, v.y, v.z};
  w.pod(f);
}
void read_vec3(EntryReader& r, glm::vec3& v) {
  float f[3];
  r.pod(f);
  v = glm::vec3(f[0], f[1], f[2]);
}

void write_kd_stats(EntryWriter& w, const KdStats& s) {
  const uint64_t v[7] = {s.depth,      s.inner_nodes,  s.leaves,      s.empty_leaves,
                         s.references, s.largest_leaf, s.large_leaves};
  w.pod(v);
}
void read_kd_stats(EntryReader& r, KdStats& s) {
  uint64_t v[7];
  r.pod(v);
  if (v[0] > UINT32_MAX || v[5] > UINT32_MAX)
    throw BadEntry("kd statistics out of range");
  s.depth = static_cast<uint32_t>(v[0]);
  s.inner_nodes = v[1];
  s.leaves = v[2];
  s.empty_leaves = v[3];
  s.references = v[4];
  s.largest_leaf = static_cast<uint32_t>(v[5]);
  s.large_leaves = v[6];
}

void write_entry(EntryWriter& w, const CompiledScene& cs, const GrugStructure* grug) {
  const Scene& sc = cs.scene;
  w.text(sc.source);
  w.vec(sc.triangles);
  const uint8_t has_camera = sc.camera.has_value();
  w.pod(has_camera);
  if (sc.camera) {
    write_vec3(w, sc.camera->position);
    write_vec3(w, sc.camera->target);
    write_vec3(w, sc.camera->up);
    w.pod(sc.camera->yfov_deg);
  }
  write_vec3(w, cs.norm.center);
  w.pod(cs.norm.scale);
  w.pod(cs.norm.margin);
  w.vec(cs.wald);
  w.vec(cs.degenerate);
  w.vec(cs.excluded);
  w.pod(cs.duplicates);
  w.vec(cs.kd.nodes);
  w.vec(cs.kd.indices);
  w.pod(cs.kd_root);
  write_kd_stats(w, cs.kd_stats);
  write_vec3(w, cs.kd_bounds.lo);
  write_vec3(w, cs.kd_bounds.hi);
  w.pod(cs.kd_seconds);
  w.pod(cs.kd_cpu_seconds);
  if (!grug)
    return;
  const uint32_t g[4] = {grug->grid, grug->grid_log2, grug->entry_bytes,
                         static_cast<uint32_t>(grug->cell_order)};
  w.pod(g);
  w.vec(grug->groups);
  w.vec(grug->subtrees.nodes);
  w.vec(grug->subtrees.indices);
  static const std::vector<uint8_t> no_table;
  w.vec(grug->hash ? *grug->hash : no_table);
  w.pod(grug->top_depth);
  write_kd_stats(w, grug->subtree_stats);
  w.pod(grug->empty_groups);
}

void read_entry(EntryReader& r, CachedScene& out, bool with_grug) {
  CompiledScene& cs = out.cs;
  Scene& sc = cs.scene;
  r.text(sc.source);
  r.vec(sc.triangles);
  uint8_t has_camera = 0;
  r.pod(has_camera);
  if (has_camera > 1)
    throw BadEntry("bad camera flag");
  if (has_camera) {
    CameraSpec c;
    read_vec3(r, c.position);
    read_vec3(r, c.target);
    read_vec3(r, c.up);
    r.pod(c.yfov_deg);
    sc.camera = c;
  }
  read_vec3(r, cs.norm.center);
  r.pod(cs.norm.scale);
  r.pod(cs.norm.margin);
  r.vec(cs.wald);
  r.vec(cs.degenerate);
  r.vec(cs.excluded);
  r.pod(cs.duplicates);
  r.vec(cs.kd.nodes);
  r.vec(cs.kd.indices);
  r.pod(cs.kd_root);
  read_kd_stats(r, cs.kd_stats);
  read_vec3(r, cs.kd_bounds.lo);
  read_vec3(r, cs.kd_bounds.hi);
  r.pod(cs.kd_seconds);
  r.pod(cs.kd_cpu_seconds);
  const size_t n = sc.triangles.size();
  if (cs.wald.size() != n || cs.degenerate.size() != n || cs.excluded.size() != n)
    throw BadEntry("per-triangle arrays of different lengths");
  if (cs.kd_root >= cs.kd.nodes.size())
    throw BadEntry("kd root outside the node array");
  if (with_grug) {
    GrugStructure g;
    uint32_t head[4];
    r.pod(head);
    if (head[3] > static_cast<uint32_t>(grug::CellOrder::MORTON))
      throw BadEntry("bad cell order");
    g.grid = head[0];
    g.grid_log2 = head[1];
    g.entry_bytes = head[2];
    g.cell_order = static_cast<grug::CellOrder>(head[3]);
    r.vec(g.groups);
    r.vec(g.subtrees.nodes);
    r.vec(g.subtrees.indices);
    auto hash = std::make_shared<std::vector<uint8_t>>();
    r.vec(*hash);
    g.hash = std::move(hash);
    r.pod(g.top_depth);
    read_kd_stats(r, g.subtree_stats);
    r.pod(g.empty_groups);
    if (g.grid_log2 > 9 || g.grid != (1u << g.grid_log2) ||
        g.hash->size() != uint64_t{g.grid} * g.grid * g.grid * g.entry_bytes)
      throw BadEntry("GrUG grid and hash table disagree");
    out.grug = std::move(g);
  }
  if (r.left() != 0)
    throw BadEntry(fmt::format("{} bytes after the last field", r.left()));
}

/// Closes a FILE* on scope exit.
struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f)
      std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

} // namespace

uint64_t xxh64(const void* data, size_t size, uint64_t seed) {
  const auto* p = static_cast<const uint8_t*>(data);
  const uint8_t* const end = p + size;
  uint64_t h;
  if (size >= 32) {
    uint64_t v1 = seed + P1 + P2;
    uint64_t v2 = seed + P2;
    uint64_t v3 = seed;
    uint64_t v4 = seed - P1;
    const uint8_t* const limit = end - 32;
    do {
      v1 = round64(v1, read64(p));
      v2 = round64(v2, read64(p + 8));
      v3 = round64(v3, read64(p + 16));
      v4 = round64(v4, read64(p + 24));
      p += 32;
    } while (p <= limit);
    h = rotl(v1, 1) + rotl(v2, 7) + rotl(v3, 12) + rotl(v4, 18);
    h = merge_round(h, v1);
    h = merge_round(h, v2);
    h = merge_round(h, v3);
    h = merge_round(h, v4);
  } else {
    h = seed + P5;
  }
  h += static_cast<uint64_t>(size);
  while (end - p >= 8) {
    h ^= round64(0, read64(p));
    h = rotl(h, 27) * P1 + P4;
    p += 8;
  }
  if (end - p >= 4) {
    h ^= static_cast<uint64_t>(read32(p)) * P1;
    h = rotl(h, 23) * P2 + P3;
    p += 4;
  }
  while (p < end) {
    h ^= static_cast<uint64_t>(*p) * P5;
    h = rotl(h, 11) * P1;
    ++p;
  }
  h ^= h >> 33;
  h *= P2;
  h ^= h >> 29;
  h *= P3;
  h ^= h >> 32;
  return h;
}

std::string SceneCacheKey::hex() const {
  return fmt::format("{:016x}{:016x}", hi, lo);
}

SceneCacheKey SceneCache::key(const std::string& scene_path, const KdBuildParams& kd,
                              const GrugParams* grug) {
  Material m;
  m.pod(FORMAT_VERSION);
  const std::vector<uint8_t>& exe = executable_digest();
  m.pod(static_cast<uint64_t>(exe.size()));
  for (uint8_t b : exe)
    m.pod(b);
  std::vector<uint8_t> bytes;
  if (!read_whole_file(scene_path, bytes))
    throw SceneError(fmt::format("{}: cannot open the file", scene_path));
  m.blob(bytes);
  const std::filesystem::path base = std::filesystem::path(scene_path).parent_path();
  for (const std::string& uri : external_buffers(bytes)) {
    std::vector<uint8_t> buffer;
    m.text(uri);
    const bool read = read_whole_file((base / uri).string(), buffer);
    m.pod(static_cast<uint8_t>(read));
    if (read)
      m.blob(buffer);
  }
  m.pod(kd.traversal_cost);
  m.pod(kd.intersect_cost);
  m.pod(kd.empty_bonus);
  m.pod(static_cast<int64_t>(kd.max_depth));
  if (grug && grug->subtree != SubtreeKind::KD)
    throw SceneError("the scene cache holds GrUG structures with kd subtrees only");
  const uint8_t has_grug = grug != nullptr;
  m.pod(has_grug);
  if (grug) {
    m.pod(grug->grid);
    m.pod(static_cast<uint32_t>(grug->entry));
    m.pod(static_cast<uint32_t>(grug->cell_order));
    // The GrUG builder's own kd parameters, when they are not the baseline's.
    m.pod(grug->kd.traversal_cost);
    m.pod(grug->kd.intersect_cost);
    m.pod(grug->kd.empty_bonus);
    m.pod(static_cast<int64_t>(grug->kd.max_depth));
  }
  return m.key();
}

SceneCache::SceneCache(std::string dir) : m_dir(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(m_dir, ec);
  if (ec) {
    vp::log_warning(COMPONENT, "cannot make the scene cache folder '{}': {}; running without it",
                    m_dir, ec.message());
    return;
  }
  if (!std::filesystem::is_directory(m_dir, ec) || access(m_dir.c_str(), W_OK | X_OK) != 0) {
    vp::log_warning(COMPONENT, "the scene cache '{}' is not a writable folder; running without it",
                    m_dir);
    return;
  }
  m_ok = true;
}

std::string SceneCache::path(const SceneCacheKey& key) const {
  return (std::filesystem::path(m_dir) / (key.hex() + SUFFIX)).string();
}

std::optional<CachedScene> SceneCache::load(const SceneCacheKey& key, bool with_grug) const {
  if (!m_ok)
    return std::nullopt;
  const std::string file = path(key);
  FilePtr f(std::fopen(file.c_str(), "rb"));
  if (!f) {
    if (errno != ENOENT)
      vp::log_warning(COMPONENT, "cannot read the scene cache entry '{}': {}; rebuilding", file,
                      std::strerror(errno));
    return std::nullopt;
  }
  try {
    struct stat st {};
    if (fstat(fileno(f.get()), &st) != 0 || !S_ISREG(st.st_mode))
      throw BadEntry("not a regular file");
    EntryReader r(f.get(), static_cast<uint64_t>(st.st_size));
    char magic[sizeof MAGIC];
    r.raw(magic, sizeof magic, "the header");
    if (std::memcmp(magic, MAGIC, sizeof MAGIC) != 0)
      throw BadEntry("not a scene cache entry (bad magic)");
    uint32_t version = 0;
    uint32_t flags = 0;
    SceneCacheKey stored;
    r.raw(&version, sizeof version, "the header");
    if (version != FORMAT_VERSION)
      throw BadEntry(fmt::format("format version {}, expected {}", version, FORMAT_VERSION));
    r.raw(&flags, sizeof flags, "the header");
    r.raw(&stored.lo, sizeof stored.lo, "the header");
    r.raw(&stored.hi, sizeof stored.hi, "the header");
    if (!(stored == key))
      throw BadEntry(fmt::format("it holds key {}", stored.hex()));
    if (flags != (with_grug ? FLAG_GRUG : 0u))
      throw BadEntry(fmt::format("flags {:#x}, expected {:#x}", flags, with_grug ? FLAG_GRUG : 0u));
    CachedScene out;
    read_entry(r, out, with_grug);
    return out;
  } catch (const BadEntry& e) {
    vp::log_warning(COMPONENT, "scene cache entry '{}' ignored: {}; rebuilding", file, e.what());
  } catch (const std::bad_alloc&) {
    vp::log_warning(COMPONENT, "scene cache entry '{}' ignored: out of memory; rebuilding", file);
  }
  return std::nullopt;
}

bool SceneCache::store(const SceneCacheKey& key, const CompiledScene& cs,
                       const GrugStructure* grug) const {
  if (!m_ok)
    return false;
  if (grug && grug->subtree != SubtreeKind::KD) {
    vp::log_warning(COMPONENT, "not caching a GrUG structure with BVH subtrees (not stored yet)");
    return false;
  }
  const std::string file = path(key);
  std::random_device rd;
  const std::string tmp =
      fmt::format("{}.tmp.{}.{:08x}{:08x}", file, static_cast<long>(getpid()), rd(), rd());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    vp::log_warning(COMPONENT, "cannot write the scene cache entry '{}': {}", tmp,
                    std::strerror(errno));
    return false;
  }
  FilePtr f(fdopen(fd, "wb"));
  if (!f) {
    ::close(fd);
    ::unlink(tmp.c_str());
    vp::log_warning(COMPONENT, "cannot write the scene cache entry '{}'", tmp);
    return false;
  }
  EntryWriter w(f.get());
  const uint32_t version = FORMAT_VERSION;
  const uint32_t flags = grug ? FLAG_GRUG : 0u;
  w.raw(MAGIC, sizeof MAGIC);
  w.raw(&version, sizeof version);
  w.raw(&flags, sizeof flags);
  w.raw(&key.lo, sizeof key.lo);
  w.raw(&key.hi, sizeof key.hi);
  write_entry(w, cs, grug);
  bool ok = w.ok() && std::fflush(f.get()) == 0;
  ok = std::fclose(f.release()) == 0 && ok;
  const int write_errno = errno;
  if (!ok || std::rename(tmp.c_str(), file.c_str()) != 0) {
    const int e = ok ? errno : write_errno;
    ::unlink(tmp.c_str());
    vp::log_warning(COMPONENT, "cannot write the scene cache entry '{}': {}", file,
                    std::strerror(e));
    return false;
  }
  return true;
}

} // namespace scene
