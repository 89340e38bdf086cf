#include "models/grug_core/grug_hash.h"

#include <stdexcept>

namespace grug {

std::string hash_error_names(uint32_t errors) {
  if (errors == HASH_OK)
    return "none";
  std::string names;
  const auto add = [&names](const char* name) {
    if (!names.empty())
      names += '|';
    names += name;
  };
  if (errors & HASH_ERR_RANGE)
    add("out-of-range");
  if (errors & HASH_ERR_NAN)
    add("nan");
  if (errors & HASH_ERR_INFINITE)
    add("infinite");
  if (errors & ~uint32_t{HASH_ERR_RANGE | HASH_ERR_NAN | HASH_ERR_INFINITE})
    add("unknown");
  return names;
}

std::vector<uint32_t> unit_grids() {
  std::vector<uint32_t> grids;
  for (unsigned b = GRID_LOG2_MIN; b <= GRID_LOG2_MAX; ++b)
    grids.push_back(1u << b);
  return grids;
}

std::string unit_grids_text() {
  const std::vector<uint32_t> grids = unit_grids();
  std::string text;
  for (size_t i = 0; i < grids.size(); ++i)
    text += (i == 0 ? "" : i + 1 == grids.size() ? " or " : ", ") + std::to_string(grids[i]);
  return text;
}

void throw_bad_grid_log2(unsigned log2) {
  throw std::invalid_argument("grug::GridSize: grid log2 " + std::to_string(log2) + " is outside " +
                              std::to_string(GRID_LOG2_MIN) + ".." + std::to_string(GRID_LOG2_MAX) +
                              " (grids " + unit_grids_text() + ")");
}

} // namespace grug
