// `explore world-info WORLD`: what a world file holds, and the most the
// explored-volume metric could reach in it.
#include "sim/world.hpp"
#include "tools/cli/commands.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace explore::cli {
namespace {

std::string vec3(const Eigen::Vector3d& v) {
  std::ostringstream s;
  // Values that print as zero print as 0.00, not -0.00 (float placement noise).
  const auto c = [](double x) { return std::abs(x) < 0.005 ? 0.0 : x; };
  s << std::fixed << std::setprecision(2) << "[" << c(v.x()) << ", " << c(v.y()) << ", " << c(v.z()) << "]";
  return s.str();
}

int worldInfo(const std::string& name) {
  const World w = loadWorldForInfo(name);
  const Eigen::AlignedBox3d mb = w.mesh.bounds();
  const double voxel = 0.5;
  const double gt = groundTruthSurfaceVolume(w, voxel);
  std::map<std::string, int> types, tags;
  for (const auto& it : w.items) {
    ++types[it.type];
    if (!it.tag.empty()) ++tags[it.tag];
  }
  std::cout << std::fixed << std::setprecision(2);
  std::cout << "world:          " << w.name << "\n";
  std::cout << "file:           " << w.source_path << "\n";
  std::cout << "description:    " << w.description << "\n";
  std::cout << "items:          " << w.items.size() << " (";
  for (auto it = types.begin(); it != types.end(); ++it) std::cout << (it == types.begin() ? "" : ", ") << it->second << " " << it->first;
  std::cout << ")\n";
  if (!tags.empty()) {
    std::cout << "tags:           ";
    for (auto it = tags.begin(); it != tags.end(); ++it) std::cout << (it == tags.begin() ? "" : ", ") << it->second << " " << it->first;
    std::cout << "\n";
  }
  std::cout << "triangles:      " << w.mesh.triangles.size() << "\n";
  std::cout << "vertices:       " << w.mesh.vertices.size() << "\n";
  std::cout << "mesh bounds:    " << vec3(mb.min()) << " .. " << vec3(mb.max()) << "\n";
  std::cout << "explore bounds: " << vec3(w.bounds.min()) << " .. " << vec3(w.bounds.max()) << "  ("
            << w.bounds.sizes().x() << " x " << w.bounds.sizes().y() << " x " << w.bounds.sizes().z() << " m)\n";
  if (w.start_error.empty())
    std::cout << "start:          " << vec3(w.start.position) << " yaw " << w.start.yaw * 180.0 / M_PI << " deg\n";
  else
    std::cout << "start:          INVALID (as given: x " << w.start.position.x() << ", y " << w.start.position.y()
              << ", yaw " << w.start.yaw * 180.0 / M_PI << " deg): " << w.start_error << "\n";
  std::cout << "surface area:   " << w.mesh.area() << " m^2\n";
  std::cout << "ground truth:   " << gt << " m^3 (" << std::llround(gt / (voxel * voxel * voxel))
            << " surface voxels of " << voxel << " m within the bounds)\n";
  std::cout << "item bounds:\n";
  for (const auto& it : w.items)
    std::cout << "  item " << it.index << " (" << it.type << (it.tag.empty() ? "" : ", tag " + it.tag) << ", "
              << it.triangle_count << " triangles): " << vec3(it.bounds.min()) << " .. " << vec3(it.bounds.max())
              << "\n";
  if (!w.start_error.empty()) {
    std::cerr << "explore: error: " << w.start_error << "\n";
    return 1;  // the world cannot be run as it stands
  }
  return 0;
}

}  // namespace

void addWorlds(CLI::App& app, int& rc) {
  auto* cmd = app.add_subcommand("worlds", "List the shipped worlds (worlds/*.yaml), one line each");
  cmd->callback([&rc] {
    const std::vector<std::string> names = shippedWorlds();
    std::size_t width = 0;
    for (const auto& n : names) width = std::max(width, n.size());
    for (const auto& n : names) {
      const WorldHeader h = readWorldHeader(n);
      std::cout << n << std::string(width + 2 - n.size(), ' ') << h.description << "\n";
    }
    rc = 0;
  });
}

void addWorldInfo(CLI::App& app, int& rc) {
  auto* cmd = app.add_subcommand("world-info", "Print a world's triangle count, bounds, start and ground-truth volume");
  auto name = std::make_shared<std::string>();
  cmd->add_option("world", *name, "world name (worlds/<name>.yaml) or path to a world YAML file")->required();
  cmd->callback([&rc, name] { rc = worldInfo(*name); });
}

}  // namespace explore::cli
