#pragma once
/// The scene compiler's error: a bad input file or a structure that cannot be built.
/// The message names the file and the field or rule that failed.

#include <stdexcept>

namespace scene {

class SceneError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace scene
