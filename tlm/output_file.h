#pragma once
/// A file a model writes while it runs (a log, a trace), named by a config key.

#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>

namespace vp {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using OutputFile = std::unique_ptr<std::FILE, FileCloser>;

/// Creates `path`, the value of config key `key`, for writing (binary), with a stdio buffer of
/// `buffer_bytes` (0: the default). When it cannot, a ConfigError naming the key, the path,
/// `owner` (the model that writes it) and the reason.
OutputFile open_output_file(const std::string& key, const std::string& path,
                            const std::string& owner, size_t buffer_bytes = 0);

} // namespace vp
