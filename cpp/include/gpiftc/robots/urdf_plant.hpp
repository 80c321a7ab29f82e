// gpiftc/robots/urdf_plant.hpp: from the run configuration's UrdfConfig to a loaded robot, for the
// dispatch (dispatch.hpp, PlantKind::urdf). A robot is parsed once per process and configuration:
// the runs of a batch share it (read-only). An edited file (another size or modification time) is
// parsed again.
#pragma once

#include "../run_config.hpp"
#include "urdf_model.hpp"

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace gpiftc {

/// The robot `c` describes (urdf_loader.hpp's load_urdf), from a process-wide cache.
inline std::shared_ptr<const UrdfRobot> load_urdf_robot(const UrdfConfig& c) {
  if (c.locked_joints.size() != c.locked_values.size())
    config_error("urdf.locked_values must have one value per urdf.locked_joints entry (" +
                 std::to_string(c.locked_joints.size()) + "), got " + std::to_string(c.locked_values.size()));
  if (c.gravity.size() != 3) config_error("urdf.gravity must have 3 entries, got " + std::to_string(c.gravity.size()));
  std::map<std::string, double> locked;
  for (size_t i = 0; i < c.locked_joints.size(); ++i) {
    if (!locked.emplace(c.locked_joints[i], c.locked_values[i]).second)
      config_error("urdf.locked_joints: joint '" + c.locked_joints[i] + "' is listed twice");
  }
  std::string key = ConfigKey::of(c);
  std::error_code ec;
  const auto size = std::filesystem::file_size(c.path, ec);
  const auto time = std::filesystem::last_write_time(c.path, ec);
  if (!ec) key += "|" + std::to_string(size) + "|" + std::to_string(time.time_since_epoch().count());

  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const UrdfRobot>> cache;
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  auto robot = std::make_shared<const UrdfRobot>(
      load_urdf(c.path, c.joints, locked, {c.gravity[0], c.gravity[1], c.gravity[2]}));
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() > 64) cache.clear();  // a long session of many robots: start again
  return cache.emplace(key, robot).first->second;
}

}  // namespace gpiftc
