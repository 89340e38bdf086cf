#include "models/cli/png_writer.h"

#include <dlfcn.h>

#include <filesystem>
#include <future>
#include <mutex>
#include <stdexcept>

namespace cli {

namespace {

using WritePng = int (*)(const char*, uint32_t, uint32_t, const uint32_t*, char*, size_t);
using WriteExr = int (*)(const char*, uint32_t, uint32_t, uint32_t, const char* const*,
                         const float*, const uint32_t*, char*, size_t);

struct Module {
  WritePng png = nullptr;
  WriteExr exr = nullptr;
};

/// The module beside the executable (a build folder), else where it is installed
/// (GRUG_IMAGE_IO_DIR: relative to the executable's folder).
Module load_module() {
  namespace fs = std::filesystem;
  const char* name = "libgrug_image_io.so";
  std::error_code ec;
  const fs::path dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
  std::string tried;
  for (const fs::path& candidate : {dir / name, dir / GRUG_IMAGE_IO_DIR / name}) {
    tried += (tried.empty() ? "" : ", ") + candidate.lexically_normal().string();
    if (!fs::exists(candidate, ec))
      continue;
    void* h = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h)
      throw std::runtime_error("cannot load the image writers " + candidate.string() + ": " +
                               dlerror());
    Module m;
    m.png = reinterpret_cast<WritePng>(dlsym(h, "grug_image_write_png"));
    m.exr = reinterpret_cast<WriteExr>(dlsym(h, "grug_image_write_exr"));
    if (!m.png || !m.exr)
      throw std::runtime_error("the image writers " + candidate.string() +
                               " lack their entry points (another grugsim's?)");
    return m;
  }
  throw std::runtime_error("the image writers' module is not installed (looked for " + tried + ")");
}

std::once_flag g_started;
std::shared_future<Module> g_module;

const Module& module() {
  start_loading_image_writers();
  return g_module.get(); // rethrows the load's error
}

void check(int ok, const char* error) {
  if (!ok)
    throw std::runtime_error(error);
}

} // namespace

void start_loading_image_writers() {
  std::call_once(g_started, [] { g_module = std::async(std::launch::async, load_module).share(); });
}

void wait_for_image_writers() {
  if (g_module.valid())
    g_module.wait();
}

void write_png(const std::string& path, uint32_t width, uint32_t height,
               const std::vector<uint32_t>& rgba) {
  if (rgba.size() != size_t{width} * height)
    throw std::runtime_error(path + ": the pixels do not fill the image");
  char error[512] = "";
  check(module().png(path.c_str(), width, height, rgba.data(), error, sizeof error), error);
}

void write_exr(const std::string& path, uint32_t width, uint32_t height,
               const std::vector<std::string>& channels, const std::vector<float>& data) {
  if (channels.empty() || data.size() != size_t{width} * height * channels.size())
    throw std::runtime_error(path + ": the data does not fill the image's channels");
  std::vector<const char*> names;
  names.reserve(channels.size());
  for (const std::string& c : channels)
    names.push_back(c.c_str());
  char error[512] = "";
  check(module().exr(path.c_str(), width, height, static_cast<uint32_t>(names.size()), names.data(),
                     data.data(), nullptr, error, sizeof error),
        error);
}

void write_exr_uint(const std::string& path, uint32_t width, uint32_t height,
                    const std::string& channel, const std::vector<uint32_t>& data) {
  if (data.size() != size_t{width} * height)
    throw std::runtime_error(path + ": the data does not fill the image");
  const char* name = channel.c_str();
  char error[512] = "";
  check(module().exr(path.c_str(), width, height, 1, &name, nullptr, data.data(), error,
                     sizeof error),
        error);
}

} // namespace cli
