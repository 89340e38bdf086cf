#include "scenes/view_table.h"

#include "scenes/scene_error.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace scene {

namespace {

glm::vec3 vec3_of(const nlohmann::json& e, const char* key, const std::string& where) {
  const auto it = e.find(key);
  if (it == e.end() || !it->is_array() || it->size() != 3)
    throw SceneError(fmt::format("{}: '{}' must be an array of three numbers", where, key));
  glm::vec3 v;
  for (int k = 0; k < 3; ++k) {
    if (!(*it)[k].is_number() || !std::isfinite((*it)[k].get<double>()))
      throw SceneError(
          fmt::format("{}: '{}' must be an array of three finite numbers", where, key));
    v[k] = (*it)[k].get<float>();
  }
  return v;
}

} // namespace

ViewTable ViewTable::load_file(const std::string& table) {
  std::ifstream f(table);
  if (!f)
    throw SceneError(fmt::format("view table '{}': cannot open", table));
  std::stringstream ss;
  ss << f.rdbuf();
  ViewTable t;
  t.m_path = table;
  t.m_text = ss.str();
  t.find(""); // checks the whole table once
  return t;
}

std::optional<CameraSpec> ViewTable::find(const std::string& scene_path) const {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(m_text);
  } catch (const nlohmann::json::parse_error& e) {
    throw SceneError(fmt::format("view table '{}': {}", m_path, e.what()));
  }
  if (!j.is_object())
    throw SceneError(fmt::format("view table '{}': not a JSON object", m_path));
  const std::string name = std::filesystem::path(scene_path).filename().string();
  std::optional<CameraSpec> found;
  for (const auto& [key, e] : j.items()) {
    if (key == "//")
      continue;
    const std::string where = fmt::format("view table '{}', entry '{}'", m_path, key);
    if (!e.is_object())
      throw SceneError(fmt::format("{}: not an object", where));
    CameraSpec spec;
    spec.position = vec3_of(e, "position", where);
    spec.target = vec3_of(e, "target", where);
    if (e.contains("up"))
      spec.up = vec3_of(e, "up", where);
    if (e.contains("light"))
      spec.light = vec3_of(e, "light", where);
    if (e.contains("fov")) {
      if (!e["fov"].is_number() ||
          !(e["fov"].get<double>() > 0.0 && e["fov"].get<double>() < 179.0))
        throw SceneError(fmt::format("{}: 'fov' must be a number of degrees in (0, 179)", where));
      spec.yfov_deg = e["fov"].get<float>();
    }
    if (key == name)
      found = spec;
  }
  return found;
}

} // namespace scene
