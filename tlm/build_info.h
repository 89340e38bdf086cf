#pragma once
/// The build's provenance, generated at build time (cmake/GrugBuildInfo.cmake): the project
/// version, the git commit the sources were built from and the build type. Library
/// grug_build_info; written into a run's stats.json and config.json (docs/frame.md).

#include <nlohmann/json.hpp>

#include <string>

namespace vp {

struct BuildInfo {
  const char* version;    ///< project(... VERSION), e.g. "0.1.0"
  const char* commit;     ///< `git describe --always --dirty --abbrev=12`, or "unknown"
  const char* build_type; ///< CMAKE_BUILD_TYPE (the configuration), e.g. "Release"
};

/// This build's provenance (the same for the whole process).
const BuildInfo& build_info();

/// {"version", "commit", "build_type", "binary"}: build_info() and the running executable's
/// path ("unknown" when /proc/self/exe cannot be read).
nlohmann::json provenance();

/// "grugsim 0.1.0 (commit 979daa0abcde, Release)" (`grugsim --version`).
std::string version_text();

} // namespace vp
