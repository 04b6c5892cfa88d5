// The bench's run key; see run_key.hpp.
#include "tools/cli/run_key.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace explore::cli {
namespace {

std::uint64_t fnv(const void* data, std::size_t n, std::uint64_t h = 14695981039346656037ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// The triangles cover the meshes a world file names: a changed mesh file changes them.
std::string meshHash(const TriangleMesh& m) {
  std::uint64_t h = fnv(nullptr, 0);
  for (const auto& v : m.vertices) {
    const float xyz[3] = {v.x(), v.y(), v.z()};
    h = fnv(xyz, sizeof xyz, h);
  }
  for (const auto& t : m.triangles) {
    const int idx[3] = {t.x(), t.y(), t.z()};
    h = fnv(idx, sizeof idx, h);
  }
  return hex(h);
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) out.push_back(l);
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(' ');
  return b == std::string::npos ? "" : s.substr(b);
}

}  // namespace

std::string fnv1a64Hex(const std::string& text) { return hex(fnv(text.data(), text.size())); }

std::string runKeyText(const std::string& version, const World& world, const std::string& world_file_text,
                       const std::string& detector, std::uint64_t seed, const Config& config) {
  std::ostringstream body;
  body << "version: " << version << "\n"
       << "world: " << world.name << "\n"
       << "world_file: " << fnv1a64Hex(world_file_text) << "\n"
       << "world_triangles: " << world.mesh.triangles.size() << " " << meshHash(world.mesh) << "\n"
       << "detector: " << detector << "\n"
       << "seed: " << seed << "\n"
       << "config:\n";
  for (const auto& l : lines(configToYaml(config))) body << "  " << l << "\n";
  return "key " + fnv1a64Hex(body.str()) + "\n" + body.str();
}

std::string runKeyHash(const std::string& key_text) {
  if (key_text.rfind("key ", 0) != 0) return "";
  return key_text.substr(4, key_text.find('\n') - 4);
}

namespace {

constexpr const char* kSummaryLine = "summary_json: ";

bool readAll(const std::filesystem::path& p, std::string& text) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  text = ss.str();
  return true;
}

// Splits off the trailing summary hash line, if there is one.
std::string splitSummaryHash(std::string& recorded) {
  const auto at = recorded.rfind(std::string("\n") + kSummaryLine);
  if (at == std::string::npos) return "";
  std::string line = recorded.substr(at + 1);
  recorded.erase(at + 1);
  line = line.substr(std::string(kSummaryLine).size());
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  return line;
}

std::string summaryHash(const std::filesystem::path& run) {
  std::string text;
  return readAll(run / "summary.json", text) ? fnv1a64Hex(text) : "";
}

}  // namespace

void writeRunKey(const std::string& run_dir, const std::string& key) {
  const std::filesystem::path run(run_dir);
  std::ofstream out(run / kRunKeyFile, std::ios::binary);
  out << key << kSummaryLine << summaryHash(run) << "\n";
  if (!out) throw std::runtime_error("bench: cannot write " + (run / kRunKeyFile).string());
}

void stampRunKey(const std::string& run_dir) {
  const std::filesystem::path run(run_dir);
  std::string recorded;
  if (!readAll(run / kRunKeyFile, recorded) || !splitSummaryHash(recorded).empty()) return;
  if (!std::filesystem::exists(run / "summary.json")) return;
  writeRunKey(run_dir, recorded);
}

std::string runKeyMismatch(const std::string& run_dir, const std::string& expected) {
  const std::filesystem::path run(run_dir);
  std::string recorded;
  if (!readAll(run / kRunKeyFile, recorded)) return std::string("no ") + kRunKeyFile + " (not made by this bench)";
  const std::string summary = splitSummaryHash(recorded);
  if (!summary.empty() && summary != summaryHash(run))
    return std::string("its summary.json is not the one keyed (the run was redone outside bench)");
  if (recorded == expected) return "";
  // Name the first input that differs; config lines get their section's name.
  const auto a = lines(recorded), b = lines(expected);
  std::string section;
  for (std::size_t i = 1; i < std::max(a.size(), b.size()); ++i) {
    const std::string x = i < a.size() ? a[i] : "(nothing)", y = i < b.size() ? b[i] : "(nothing)";
    if (x == y) {
      // "  episode:" opens a section of the config block.
      if (x.size() > 2 && x.compare(0, 2, "  ") == 0 && x[2] != ' ' && x.back() == ':')
        section = trim(x).substr(0, trim(x).size() - 1) + ".";
      continue;
    }
    const auto colon = y.find(':');
    const bool in_config = y.compare(0, 4, "    ") == 0 && colon != std::string::npos;
    if (in_config || (y.find(':') != std::string::npos && x.substr(0, x.find(':')) == y.substr(0, colon))) {
      const std::string name = (in_config ? section : "") + trim(y.substr(0, colon));
      const auto xc = x.find(':');
      return name + ": " + (xc == std::string::npos ? x : trim(x.substr(xc + 1))) + " in the run, " +
             trim(y.substr(colon + 1)) + " now";
    }
    return "'" + trim(x) + "' in the run, '" + trim(y) + "' now";
  }
  return "the key differs";
}

}  // namespace explore::cli
