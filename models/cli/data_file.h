#pragma once
/// The files grugsim ships with (the default scene, the view table, the frame firmware), found
/// by their path relative to the build folder: beside the executable in a build folder
/// (build/release/scenes/views.json), or under ../share/grugsim of an installed one.

#include <filesystem>
#include <string>

namespace cli {

/// `relative` beside the executable, else under <executable's folder>/../share/grugsim; "" when
/// neither has it (or the executable's path is unknown).
std::string data_file(const std::filesystem::path& relative);

} // namespace cli
