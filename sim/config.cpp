#include "sim/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/stat.h>

#ifndef EXPLORE_DEFAULT_ROOT
#define EXPLORE_DEFAULT_ROOT ""
#endif

namespace explore {
namespace {

// A config file is a page of settings; anything far larger is not one.
constexpr long kMaxConfigBytes = 1 << 20;

bool fileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// Reads one scalar into a field, with errors that name origin and key.
struct Reader {
  const std::string& origin;
  std::string key;

  [[noreturn]] void fail(const std::string& what) const {
    throw ConfigError(origin + ": key '" + key + "': " + what);
  }
  template <class T>
  T scalar(const YAML::Node& n, const char* type) const {
    const std::string a = std::string(std::string("aeiou").find(type[0]) != std::string::npos ? "an " : "a ") + type;
    if (!n.IsScalar()) fail("expected " + a);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail("expected " + a + ", got '" + n.Scalar() + "'");
    }
  }
  void read(const YAML::Node& n, double& out) const {
    const double v = scalar<double>(n, "number");
    if (!std::isfinite(v)) fail("must be finite, got '" + n.Scalar() + "'");
    out = v;
  }
  void read(const YAML::Node& n, int& out) const {
    out = scalar<int>(n, "integer");
  }
  void read(const YAML::Node& n, long& out) const {
    out = scalar<long>(n, "integer");
  }
  void read(const YAML::Node& n, long long& out) const {
    out = scalar<long long>(n, "integer");
  }
  void read(const YAML::Node& n, std::uint64_t& out) const {
    // Plain decimal digits only: yaml-cpp would take "-1" as 2^64 - 1.
    if (!n.IsScalar()) fail("expected an integer in [0, 18446744073709551615]");
    const std::string& t = n.Scalar();
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size() || t.find_first_not_of("0123456789") != std::string::npos)
      fail("expected an integer in [0, 18446744073709551615], got '" + t + "'");
    out = v;
  }
  void read(const YAML::Node& n, bool& out) const {
    out = scalar<bool>(n, "boolean (true/false)");
  }
  void read(const YAML::Node& n, std::string& out) const {
    out = scalar<std::string>(n, "string");
  }
  void read(const YAML::Node& n, std::vector<double>& out) const {
    if (!n.IsSequence()) fail("expected a list of numbers");
    std::vector<double> v;
    for (const auto& e : n) {
      double d = 0;
      read(e, d);
      v.push_back(d);
    }
    out = v;
  }
};

// The keys of a mapping as strings: a key that is a list or a mapping, or one given
// twice, is an error naming `where` (yaml-cpp itself keeps the first of duplicates).
std::vector<std::string> mappingKeys(const YAML::Node& map, const std::string& origin, const std::string& where) {
  std::vector<std::string> keys;
  std::set<std::string> seen;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar())
      throw ConfigError(origin + ": " + (where.empty() ? std::string("top level") : "key '" + where + "'") +
                        ": a key must be a plain name, not a list or mapping");
    const std::string k = kv.first.Scalar();
    if (!seen.insert(k).second)
      throw ConfigError(origin + ": duplicate key '" + (where.empty() ? k : where + "." + k) + "'");
    keys.push_back(k);
  }
  return keys;
}

// Applies a YAML mapping {section: {key: value}} to a Config; rejects unknown keys.
struct Applier {
  const YAML::Node& root;
  const std::string& origin;
  std::set<std::string> known_sections;

  struct Fields {
    const YAML::Node& node;
    const std::string& origin;
    std::string section;
    std::set<std::string> known;
    template <class T>
    void operator()(const char* key, T& field) {
      known.insert(key);
      const YAML::Node n = node[key];
      if (!n) return;
      Reader r{origin, section + "." + key};
      r.read(n, field);
    }
  };

  template <class P>
  void section(const char* name, P& params) {
    known_sections.insert(name);
    const YAML::Node n = root[name];
    if (!n) return;
    if (n.IsNull()) return;
    if (!n.IsMap()) throw ConfigError(origin + ": key '" + name + "': expected a mapping of keys");
    const std::vector<std::string> keys = mappingKeys(n, origin, name);
    Fields f{n, origin, name, {}};
    params.visit(f);
    for (const std::string& k : keys) {
      if (!f.known.count(k))
        throw ConfigError(origin + ": unknown key '" + std::string(name) + "." + k + "'");
    }
  }
};

void applyNode(Config& config, const YAML::Node& root, const std::string& origin) {
  if (!root || root.IsNull()) return;
  if (!root.IsMap()) throw ConfigError(origin + ": expected a mapping of sections at the top level");
  const std::vector<std::string> keys = mappingKeys(root, origin, "");
  Applier a{root, origin, {}};
  try {
    config.visit(a);
  } catch (const YAML::Exception& e) {
    // Whatever yaml-cpp still refuses (it should not get here): one line naming the file.
    throw ConfigError(origin + ": malformed YAML: " + e.msg);
  }
  for (const std::string& k : keys)
    if (!a.known_sections.count(k)) throw ConfigError(origin + ": unknown section '" + k + "'");
}

// The shortest text that reads back as exactly `v` (0.3, not 0.29999999999999999).
std::string shortestNumber(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A string as a YAML scalar: plain when it cannot be read as anything else, otherwise
// double-quoted with escapes.
std::string yamlString(const std::string& v) {
  static const std::set<std::string> special = {"true", "false", "yes", "no", "on", "off", "null", "y", "n"};
  std::string lower;
  for (char c : v) lower += char(std::tolower(static_cast<unsigned char>(c)));
  bool plain = !v.empty() && (std::isalpha(static_cast<unsigned char>(v[0])) || v[0] == '_' || v[0] == '/') &&
               !special.count(lower);
  for (char c : v)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || std::string("_./+-").find(c) != std::string::npos))
      plain = false;
  if (plain) return v;
  std::string out = "\"";
  for (char c : v) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\x%02x", static_cast<unsigned char>(c));
      out += esc;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// Writes a Config back as YAML: `section:` then `  key: value` lines, in visit order.
struct Emitter {
  std::string& out;
  struct Fields {
    std::string& out;
    template <class T>
    void operator()(const char* key, const T& field) {
      out += std::string("  ") + key + ": " + text(field) + "\n";
    }
    static std::string text(double v) { return shortestNumber(v); }
    static std::string text(int v) { return std::to_string(v); }
    static std::string text(long v) { return std::to_string(v); }
    static std::string text(long long v) { return std::to_string(v); }
    static std::string text(std::uint64_t v) { return std::to_string(v); }
    static std::string text(bool v) { return v ? "true" : "false"; }
    static std::string text(const std::string& v) { return yamlString(v); }
    static std::string text(const std::vector<double>& v) {
      std::string s = "[";
      for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + shortestNumber(v[i]);
      return s + "]";
    }
  };
  template <class P>
  void section(const char* name, P& params) {
    out += std::string(name) + ":\n";
    Fields f{out};
    params.visit(f);
  }
};

}  // namespace

void applyConfigFile(Config& config, const std::string& path) {
  if (!fileExists(path)) throw ConfigError(path + ": config file not found or not readable");
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && st.st_size > kMaxConfigBytes)
    throw ConfigError(path + ": config file larger than " + std::to_string(kMaxConfigBytes) + " bytes");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path + ": cannot read the config file");
  applyConfigText(config, text.str(), path);
}

void applyConfigText(Config& config, const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": malformed YAML: " + e.what());
  }
  applyNode(config, root, origin);
}

void applyConfigSet(Config& config, const std::string& assignment) {
  const std::string origin = "--set " + assignment;
  const auto eq = assignment.find('=');
  const auto dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw ConfigError(origin + ": expected section.key=value");
  const std::string section = assignment.substr(0, dot);
  const std::string key = assignment.substr(dot + 1, eq - dot - 1);
  const std::string value = assignment.substr(eq + 1);
  YAML::Node v;
  try {
    v = YAML::Load(value.empty() ? "~" : value);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": malformed value: " + e.what());
  }
  YAML::Node root;
  root[section][key] = v;
  applyNode(config, root, origin);
}

void validateConfig(const Config& c, const std::string& origin) {
  auto positive = [&](const char* key, double v) {
    if (!(v > 0)) {
      std::ostringstream s;
      s << origin << ": key '" << key << "': must be > 0, got " << v;
      throw ConfigError(s.str());
    }
  };
  auto nonneg = [&](const char* key, double v) {
    if (!(v >= 0)) {
      std::ostringstream s;
      s << origin << ": key '" << key << "': must be >= 0, got " << v;
      throw ConfigError(s.str());
    }
  };
  auto unit = [&](const char* key, double v) {
    if (!(v >= 0 && v <= 1)) {
      std::ostringstream s;
      s << origin << ": key '" << key << "': must be within [0, 1], got " << v;
      throw ConfigError(s.str());
    }
  };
  auto ordered = [&](const char* lo_key, double lo, const char* hi_key, double hi) {
    if (!(lo <= hi)) {
      std::ostringstream s;
      s << origin << ": key '" << lo_key << "' (" << lo << ") must not exceed '" << hi_key << "' (" << hi
        << ")";
      throw ConfigError(s.str());
    }
  };
  positive("lidar.channels", c.lidar.channels);
  positive("lidar.azimuth_samples", c.lidar.azimuth_samples);
  positive("lidar.rate_hz", c.lidar.rate_hz);
  nonneg("lidar.min_range", c.lidar.min_range);
  positive("lidar.max_range", c.lidar.max_range);
  ordered("lidar.min_range", c.lidar.min_range, "lidar.max_range", c.lidar.max_range);
  ordered("lidar.vertical_min_deg", c.lidar.vertical_min_deg, "lidar.vertical_max_deg", c.lidar.vertical_max_deg);
  nonneg("lidar.noise_sigma", c.lidar.noise_sigma);
  positive("vehicle.length", c.vehicle.length);
  positive("vehicle.width", c.vehicle.width);
  positive("vehicle.body_height", c.vehicle.body_height);
  positive("vehicle.sensor_height", c.vehicle.sensor_height);
  positive("vehicle.mass", c.vehicle.mass);
  positive("vehicle.max_speed", c.vehicle.max_speed);
  positive("vehicle.max_accel", c.vehicle.max_accel);
  positive("vehicle.max_yaw_rate_deg", c.vehicle.max_yaw_rate_deg);
  positive("vehicle.physics_hz", c.vehicle.physics_hz);
  positive("map.resolution", c.map.resolution);
  unit("map.prob_hit", c.map.prob_hit);
  unit("map.prob_miss", c.map.prob_miss);
  unit("map.occ_threshold", c.map.occ_threshold);
  unit("map.clamp_min", c.map.clamp_min);
  unit("map.clamp_max", c.map.clamp_max);
  ordered("map.clamp_min", c.map.clamp_min, "map.clamp_max", c.map.clamp_max);
  positive("map.max_range", c.map.max_range);
  positive("terrain.sensor_height", c.terrain.sensor_height);
  positive("terrain.footprint_radius", c.terrain.footprint_radius);
  positive("terrain.vehicle_height", c.terrain.vehicle_height);
  positive("terrain.max_slope_deg", c.terrain.max_slope_deg);
  positive("rrt.steer_max", c.rrt.steer_max);
  positive("rrt.steer_min", c.rrt.steer_min);
  ordered("rrt.steer_min", c.rrt.steer_min, "rrt.steer_max", c.rrt.steer_max);
  positive("rrt.mapping_range", c.rrt.mapping_range);
  positive("gain.radius", c.gain.radius);
  positive("gain.z_minus", c.gain.z_minus);
  positive("gain.z_plus", c.gain.z_plus);
  nonneg("gain.min_effective_gain", c.gain.min_effective_gain);
  positive("ada.tau", c.ada.tau);
  positive("ada.attempt_cap", c.ada.attempt_cap);
  auto oneOf = [&](const char* key, const std::string& v, const std::vector<std::string>& allowed) {
    std::string list;
    for (const std::string& a : allowed) {
      if (v == a) return;
      list += (list.empty() ? "" : ", ") + a;
    }
    throw ConfigError(origin + ": key '" + key + "': must be one of " + list + ", got '" + v + "'");
  };
  oneOf("ada.stop_rule", c.ada.stop_rule, {"new_nodes", "window_nodes"});
  std::vector<std::string> isas = {"auto"};
  isas.insert(isas.end(), embreeIsas().begin(), embreeIsas().end());
  oneOf("lidar.embree_isa", c.lidar.embree_isa, isas);
  oneOf("ada.attempt_limit", c.ada.attempt_limit, {"loop_count", "cap"});
  oneOf("dsvp.keep", c.dsvp.keep, {"graph", "window"});
  oneOf("rrt.edge_check", c.rrt.edge_check, {"box", "view"});
  oneOf("terrain.follow_unseen_cars", c.terrain.follow_unseen_cars, {"ground", "above", "none"});
  oneOf("gain.fov_rule", c.gain.fov_rule, {"code", "symmetric", "off"});
  oneOf("episode.window_cadence", c.episode.window_cadence, {"goal", "period"});
  oneOf("planner.frontier_check", c.planner.frontier_check, {"turn", "body"});
  oneOf("planner.relocation_gain", c.planner.relocation_gain, {"stored", "fresh"});
  oneOf("planner.climb_from", c.planner.climb_from, {"highest", "robot"});
  oneOf("obstacle_grid.walls", c.obstacle_grid.walls, {"cell", "points"});
  positive("rrt.loop_count_factor", c.rrt.loop_count_factor);
  nonneg("rrt.edge_box_x", c.rrt.edge_box_x);
  nonneg("rrt.edge_box_y", c.rrt.edge_box_y);
  nonneg("rrt.edge_box_z", c.rrt.edge_box_z);
  positive("gain.vertical_fov_deg", c.gain.vertical_fov_deg);
  nonneg("episode.goal_min_interval_s", c.episode.goal_min_interval_s);
  positive("dsvp.bias_tries", c.dsvp.bias_tries);
  positive("dsvp.frontier_resolution", c.dsvp.frontier_resolution);
  positive("dsvp.frontier_filter", c.dsvp.frontier_filter);
  positive("dsvp.frontier_search_box", c.dsvp.frontier_search_box);
  nonneg("dsvp.min_vertex_dist", c.dsvp.min_vertex_dist);
  positive("dsvp.half_extent", c.dsvp.half_extent);
  unit("dsvp.bias_fraction", c.dsvp.bias_fraction);
  positive("dsvp.cutoff_new_nodes", c.dsvp.cutoff_new_nodes);
  positive("follower.cruise_speed", c.follower.cruise_speed);
  positive("follower.lookahead", c.follower.lookahead);
  positive("planner.stuck_time", c.planner.stuck_time);
  nonneg("planner.path_cost_weight", c.planner.path_cost_weight);
  positive("planner.merge_radius", c.planner.merge_radius);
  positive("planner.connect_radius", c.planner.connect_radius);
  positive("planner.goal_reached", c.planner.goal_reached);
  nonneg("planner.blacklist_radius", c.planner.blacklist_radius);
  nonneg("planner.retry_abandoned", c.planner.retry_abandoned);
  nonneg("planner.complete_time", c.planner.complete_time);
  nonneg("planner.frontier_check_range", c.planner.frontier_check_range);
  nonneg("planner.centre_shift", c.planner.centre_shift);
  nonneg("planner.climb_first", c.planner.climb_first);
  positive("planner.centre_enough", c.planner.centre_enough);
  unit("safety.view_cell_extent", c.safety.view_cell_extent);
  positive("safety.side_clearance", c.safety.side_clearance);
  ordered("safety.side_clearance", c.safety.side_clearance, "safety.clearance", c.safety.clearance);
  nonneg("safety.creep_speed", c.safety.creep_speed);
  if (!(c.planner.switch_ratio >= 1.0)) {
    std::ostringstream s;
    s << origin << ": key 'planner.switch_ratio': must be >= 1, got " << c.planner.switch_ratio;
    throw ConfigError(s.str());
  }
  positive("planner.max_connections", c.planner.max_connections);
  positive("planner.fresh_gain_max", c.planner.fresh_gain_max);
  positive("follower.max_yaw_rate_deg", c.follower.max_yaw_rate_deg);
  ordered("follower.slow_heading_deg", c.follower.slow_heading_deg, "follower.turn_in_place_deg",
          c.follower.turn_in_place_deg);
  nonneg("follower.min_speed", c.follower.min_speed);
  positive("follower.brake_decel", c.follower.brake_decel);
  positive("vehicle.stall_time_s", c.vehicle.stall_time_s);
  nonneg("vehicle.collision_gap_s", c.vehicle.collision_gap_s);
  unit("vehicle.obstacle_normal_z", c.vehicle.obstacle_normal_z);
  nonneg("terrain.obstacle_height", c.terrain.obstacle_height);
  positive("terrain.max_step", c.terrain.max_step);
  nonneg("terrain.search_up", c.terrain.search_up);
  nonneg("terrain.search_down", c.terrain.search_down);
  nonneg("terrain.follow_ground", c.terrain.follow_ground);
  nonneg("obstacle_grid.levels", c.obstacle_grid.levels);
  nonneg("obstacle_grid.raised", c.obstacle_grid.raised);
  positive("terrain.slope_radius", c.terrain.slope_radius);
  positive("render.voxel_m", c.render.voxel_m);
  positive("episode.duration_s", c.episode.duration_s);
  positive("episode.planning_period_s", c.episode.planning_period_s);
  nonneg("episode.snapshot_every_s", c.episode.snapshot_every_s);
  positive("render.width", c.render.width);
  positive("render.height", c.render.height);

  // Sizes, against the limits (before anything is allocated for them).
  const Limits& L = c.limits;
  positive("limits.max_world_extent_m", L.max_world_extent_m);
  positive("limits.max_abs_coordinate_m", L.max_abs_coordinate_m);
  positive("limits.max_item_triangles", double(L.max_item_triangles));
  positive("limits.max_total_triangles", double(L.max_total_triangles));
  positive("limits.max_mesh_file_bytes", double(L.max_mesh_file_bytes));
  positive("limits.max_index_cells", double(L.max_index_cells));
  positive("limits.max_ground_truth_cells", double(L.max_ground_truth_cells));
  positive("limits.max_explored_cells", double(L.max_explored_cells));
  positive("limits.max_rays_per_scan", double(L.max_rays_per_scan));
  positive("limits.max_ray_cells_per_scan", double(L.max_ray_cells_per_scan));
  positive("limits.max_render_px", L.max_render_px);
  positive("limits.max_duration_s", L.max_duration_s);
  auto atMost = [&](const char* key, double v, const char* limit_key, double limit, const char* what = "") {
    if (!(v <= limit)) {
      std::ostringstream s;
      s << origin << ": key '" << key << "': " << v << what << " exceeds the limit " << limit << " ('"
        << limit_key << "')";
      throw ConfigError(s.str());
    }
  };
  auto angle = [&](const char* key, double v) {
    if (!(v > -90 && v < 90)) {
      std::ostringstream s;
      s << origin << ": key '" << key << "': must be within (-90, 90) degrees, got " << v;
      throw ConfigError(s.str());
    }
  };
  angle("lidar.vertical_min_deg", c.lidar.vertical_min_deg);
  angle("lidar.vertical_max_deg", c.lidar.vertical_max_deg);
  for (double a : c.lidar.vertical_angles_deg) angle("lidar.vertical_angles_deg", a);
  const double channels =
      c.lidar.vertical_angles_deg.empty() ? double(c.lidar.channels) : double(c.lidar.vertical_angles_deg.size());
  const double rays = channels * double(c.lidar.azimuth_samples);  // in double: no int overflow
  atMost(c.lidar.vertical_angles_deg.empty() ? "lidar.channels" : "lidar.vertical_angles_deg", rays,
         "limits.max_rays_per_scan", double(L.max_rays_per_scan), " rays per scan (channels x azimuth_samples)");
  const double ray_cells = rays * std::min(c.lidar.max_range, c.map.max_range) / c.map.resolution;
  atMost("map.resolution", ray_cells, "limits.max_ray_cells_per_scan", double(L.max_ray_cells_per_scan),
         " map cells traversed per scan (rays x min(lidar, map max_range) / resolution)");
  auto pixels = [&](const char* key, int v) {
    if (v < 16 || v > L.max_render_px) {
      std::ostringstream s;
      s << origin << ": key '" << key << "': must be within 16.." << L.max_render_px
        << " px ('limits.max_render_px'), got " << v;
      throw ConfigError(s.str());
    }
  };
  pixels("render.width", c.render.width);
  pixels("render.height", c.render.height);
  atMost("episode.duration_s", c.episode.duration_s, "limits.max_duration_s", L.max_duration_s, " s");
  atMost("episode.snapshot_every_s", c.episode.snapshot_every_s, "limits.max_duration_s", L.max_duration_s, " s");
  atMost("episode.planning_period_s", c.episode.planning_period_s, "limits.max_duration_s", L.max_duration_s,
         " s");
  // Ticks are counted in a long: keep them far inside its range (1e12 steps would be
  // months of wall time anyway).
  if (!(c.episode.duration_s * c.vehicle.physics_hz <= 1e12)) {
    std::ostringstream s;
    s << origin << ": key 'vehicle.physics_hz': " << c.vehicle.physics_hz << " Hz over episode.duration_s "
      << c.episode.duration_s << " s is more than 1e12 physics steps";
    throw ConfigError(s.str());
  }
}

void validateConfigForWorld(const Config& c, const World& world, const std::string& origin) {
  // Every coordinate the run may map: the mesh plus the 2 m the vehicle may leave it
  // by, and the bounds. OctoMap's keys reach kOctomapHalfCells cells from the origin.
  Eigen::AlignedBox3d box = world.mesh.bounds();
  box.extend(world.bounds);
  const double reach = std::max(box.min().cwiseAbs().maxCoeff(), box.max().cwiseAbs().maxCoeff()) + 2.0;
  const double cells = reach / c.map.resolution;
  if (!(cells < kOctomapHalfCells)) {
    std::ostringstream s;
    s << origin << ": key 'map.resolution': " << c.map.resolution << " m gives " << cells
      << " map cells from the origin to the farthest point of world '" << world.name << "' (" << reach
      << " m); OctoMap's limit is " << kOctomapHalfCells;
    throw ConfigError(s.str());
  }
}

std::string sourceRoot() {
  if (const char* env = std::getenv("EXPLORE_ROOT"); env && *env) return env;
  return EXPLORE_DEFAULT_ROOT;
}

std::vector<std::string> configProfiles() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(sourceRoot() + "/config/worlds", ec))
    if (e.path().extension() == ".yaml") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

Config loadRunConfig(const std::string& profile, const std::string& detector,
                     const std::vector<std::string>& user_files, const std::vector<std::string>& sets,
                     std::vector<std::string>* layers) {
  Config c;
  std::vector<std::string> applied;
  const std::string root = sourceRoot() + "/";
  const auto layer = [&](const std::string& rel) {
    applyConfigFile(c, root + rel);
    applied.push_back(rel);
  };
  layer("config/base.yaml");
  if (!profile.empty()) {
    if (!fileExists(root + "config/worlds/" + profile + ".yaml")) {
      std::string known;
      for (const auto& p : configProfiles()) known += (known.empty() ? "" : ", ") + p;
      throw ConfigError("profile '" + profile + "': no such config profile (config/worlds/" + profile +
                        ".yaml; there are: " + known + ")");
    }
    layer("config/worlds/" + profile + ".yaml");
  }
  if (fileExists(root + "config/detectors/" + detector + ".yaml")) layer("config/detectors/" + detector + ".yaml");
  std::string origin = "config";
  for (const auto& f : user_files) {
    applyConfigFile(c, f);
    applied.push_back(f);
    origin = f;
  }
  for (const auto& s : sets) {
    applyConfigSet(c, s);
    applied.push_back("--set " + s);
  }
  if (!sets.empty()) origin += " (with --set)";
  validateConfig(c, origin);
  if (layers) *layers = applied;
  return c;
}

std::string configToYaml(const Config& config) {
  std::string out;
  Emitter e{out};
  const_cast<Config&>(config).visit(e);
  return out;
}

}  // namespace explore
