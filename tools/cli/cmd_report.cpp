// explore report DIR: one self-contained HTML page of a bench or a run directory:
// the tables, Fig. 4 and Fig. 5 as inline SVG (from tools/plot --svg), the final
// snapshots, the time-lapse where there is one, and each run's config. Nothing in
// it is fetched: images and video are data: URIs, so the file can be mailed.
#include "sim/bench_table.hpp"
#include "sim/config.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/run_key.hpp"
#include "tools/cli/version.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace explore::cli {
namespace {

// Larger time-lapses are linked instead of inlined: the page stays loadable.
constexpr std::uintmax_t kMaxInlineVideo = 24u << 20;

struct ReportOptions {
  std::string dir;
  std::string out;  // default DIR/report.html
};

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("report: cannot read " + p.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string esc(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16 | static_cast<unsigned char>(in[i + 1]) << 8 |
                       static_cast<unsigned char>(in[i + 2]);
    out += {k[v >> 18], k[v >> 12 & 63], k[v >> 6 & 63], k[v & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += {k[v >> 18], k[v >> 12 & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16 | static_cast<unsigned char>(in[i + 1]) << 8;
    out += {k[v >> 18], k[v >> 12 & 63], k[v >> 6 & 63], '='};
  }
  return out;
}

std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::string t = row;
  if (!t.empty() && t.front() == '|') t.erase(0, 1);
  if (!t.empty() && t.back() == '|') t.pop_back();
  std::stringstream ss(t);
  std::string c;
  while (std::getline(ss, c, '|')) {
    const auto b = c.find_first_not_of(' '), e = c.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? "" : c.substr(b, e - b + 1));
  }
  return out;
}

// The Markdown that bench writes (headings, paragraphs, pipe tables) as HTML.
std::string markdownToHtml(const std::string& md) {
  std::ostringstream o;
  std::istringstream in(md);
  std::string line, para;
  std::vector<std::string> table;
  auto flushPara = [&] {
    if (!para.empty()) o << "<p class=\"md\">" << esc(para) << "</p>\n";
    para.clear();
  };
  auto flushTable = [&] {
    if (table.empty()) return;
    o << "<table>\n";
    bool head = true;
    for (const auto& r : table) {
      if (r.find_first_not_of("|-: ") == std::string::npos) continue;  // the |---| line
      o << "<tr>";
      for (const auto& c : cells(r)) o << (head ? "<th>" : "<td>") << esc(c) << (head ? "</th>" : "</td>");
      o << "</tr>\n";
      head = false;
    }
    o << "</table>\n";
    table.clear();
  };
  while (std::getline(in, line)) {
    if (!line.empty() && line.front() == '|') {
      flushPara();
      table.push_back(line);
      continue;
    }
    flushTable();
    if (line.rfind("#", 0) == 0) {
      flushPara();
      const auto level = line.find_first_not_of('#');
      const std::string text = line.substr(std::min(line.size(), level + 1));
      o << (level <= 1 ? "<h3>" : "<h4>") << esc(text) << (level <= 1 ? "</h3>" : "</h4>") << "\n";
    } else if (line.find_first_not_of(' ') == std::string::npos) {
      flushPara();
    } else {
      para += (para.empty() ? "" : "\n") + line;
    }
  }
  flushTable();
  flushPara();
  return o.str();
}

// Makes an SVG's ids unique in the page (matplotlib reuses glyph and clip ids in
// every figure), then returns it without its XML prolog, for inlining.
std::string inlineSvg(const std::string& svg, const std::string& prefix) {
  std::string s = svg.substr(std::min(svg.size(), svg.find("<svg")));
  for (const std::string& from : {std::string("id=\""), std::string("href=\"#"), std::string("url(#")}) {
    std::string out;
    std::size_t at = 0, hit;
    while ((hit = s.find(from, at)) != std::string::npos) {
      out.append(s, at, hit - at).append(from).append(prefix);
      at = hit + from.size();
    }
    s = out.append(s, at, std::string::npos);
  }
  return s;
}

std::vector<fs::path> sortedFiles(const fs::path& dir, const std::string& prefix, const std::string& ext) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && e.path().extension() == ext) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct Run {
  std::string name;
  fs::path dir;
  RunSummary summary;
  bool has_summary = false;
};

Run loadRun(const fs::path& dir) {
  Run r;
  r.dir = dir;
  r.name = dir.filename().string();
  if (r.name.empty() || r.name == ".") r.name = fs::absolute(dir).lexically_normal().parent_path().filename().string();
  if (fs::exists(dir / "summary.json")) {
    try {
      r.summary = readSummaryJson((dir / "summary.json").string());
      r.has_summary = true;
    } catch (const BenchError& e) {
      std::cerr << "explore: warning: report: " << e.what() << "\n";
    }
  }
  return r;
}

std::string num(double v, int decimals) {
  if (!(v == v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Runs tools/plot --svg on the runs into a temporary directory; returns the SVGs
// by file name, or the reason there are none.
std::vector<std::pair<std::string, std::string>> plots(const std::vector<Run>& runs, std::string& error) {
  std::vector<std::pair<std::string, std::string>> out;
  const fs::path plot = fs::path(sourceRoot()) / "tools" / "plot";
  if (!fs::exists(plot)) {
    error = plot.string() + " not found";
    return out;
  }
  std::string tmpl = (fs::temp_directory_path() / "explore-report-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) {
    error = "cannot make a temporary directory";
    return out;
  }
  const fs::path tmp = tmpl;
  auto quote = [](const std::string& s) {
    std::string q = "'";
    for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  std::string cmd = quote(plot.string()) + " --svg --out " + quote((tmp / "plots").string());
  for (const auto& r : runs) cmd += " " + quote(r.dir.string());
  cmd += " > " + quote((tmp / "plot.log").string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::string last, line;
    std::ifstream log(tmp / "plot.log");
    while (std::getline(log, line))
      if (!line.empty()) last = line;
    error = "tools/plot failed: " + (last.empty() ? "exit " + std::to_string(rc) : last);
  } else {
    for (const auto& p : sortedFiles(tmp / "plots", "", ".svg")) out.push_back({p.stem().string(), readFile(p)});
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  return out;
}

const char* kStyle = R"CSS(
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1200px; color: #222; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: .85em; }
th, td { border: 1px solid #ccc; padding: .25em .5em; text-align: right; }
th { background: #f0f0f0; } td:first-child, th:first-child { text-align: left; }
p.md { white-space: pre-line; }
figure { margin: .5em; } figcaption { font-size: .8em; color: #555; }
figure.plot svg { max-width: 100%; height: auto; }
.grid { display: grid; grid-template-columns: repeat(auto-fill, minmax(270px, 1fr)); gap: .5em; }
.grid img { width: 100%; border: 1px solid #ddd; }
video { max-width: 100%; }
pre { background: #f7f7f7; padding: .6em; overflow-x: auto; font-size: .8em; max-height: 30em; }
.note { color: #a40; }
)CSS";

int runReport(const ReportOptions& o) {
  const fs::path dir(o.dir);
  const bool bench = fs::is_directory(dir / "runs");
  const bool single = !bench && (fs::exists(dir / "summary.json") || fs::exists(dir / "metrics.csv"));
  if (!bench && !single)
    throw std::runtime_error("report: " + o.dir +
                             " is neither a bench directory (with runs/) nor a run directory (with summary.json)");
  const fs::path out = o.out.empty() ? dir / "report.html" : fs::path(o.out);

  std::vector<Run> runs;
  if (single) {
    runs.push_back(loadRun(dir));
  } else {
    // The runs of the last bench call (runs.txt), else every run directory.
    std::vector<std::string> names;
    if (fs::exists(dir / "runs.txt")) {
      std::istringstream in(readFile(dir / "runs.txt"));
      std::string n;
      while (std::getline(in, n))
        if (!n.empty() && fs::is_directory(dir / "runs" / n)) names.push_back(n);
    } else {
      for (const auto& e : fs::directory_iterator(dir / "runs"))
        if (e.is_directory() && fs::exists(e.path() / "summary.json")) names.push_back(e.path().filename().string());
      std::sort(names.begin(), names.end());
    }
    for (const auto& n : names) runs.push_back(loadRun(dir / "runs" / n));
  }

  std::ostringstream h;
  const std::string title = std::string(bench ? "bench " : "run ") + fs::absolute(dir).lexically_normal().string();
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<link rel=\"icon\" href=\"data:,\">\n"  // no favicon request
    << "<title>explore report: " << esc(title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n"
    << "<h1>explore report: " << esc(title) << "</h1>\n"
    << "<p>" << runs.size() << " run" << (runs.size() == 1 ? "" : "s") << "; written by explore "
    << esc(programVersion()) << ".</p>\n"
    << "<nav><a href=\"#tables\">tables</a> · <a href=\"#curves\">curves</a> · <a href=\"#snapshots\">"
       "snapshots</a> · <a href=\"#timelapse\">time-lapse</a> · <a href=\"#runs\">runs and configs</a></nav>\n";

  // Tables.
  h << "<h2 id=\"tables\">Tables</h2>\n";
  if (bench) {
    for (const char* f : {"comparison.md", "table.md"}) {
      if (fs::exists(dir / f))
        h << "<section class=\"md-file\" data-file=\"" << f << "\">\n" << markdownToHtml(readFile(dir / f))
          << "</section>\n";
      else
        h << "<p class=\"note\">no " << f << " (run explore bench to write it)</p>\n";
    }
    // Tables of earlier bench calls in this directory.
    std::vector<fs::path> kept;
    if (fs::is_directory(dir / "tables"))
      for (const auto& e : fs::directory_iterator(dir / "tables"))
        if (fs::exists(e.path() / "table.md")) kept.push_back(e.path());
    std::sort(kept.begin(), kept.end());
    const std::string latest = fs::exists(dir / "table.md") ? readFile(dir / "table.md") : "";
    for (const auto& k : kept) {
      const std::string t = readFile(k / "table.md");
      if (t == latest) continue;
      h << "<details><summary>earlier bench call: tables/" << esc(k.filename().string()) << "</summary>\n"
        << markdownToHtml(t) << "</details>\n";
    }
  } else if (!runs.empty() && runs[0].has_summary) {
    h << "<table>\n<tr><th>summary.json</th><th>value</th></tr>\n";
    for (const auto& [k, v] : runs[0].summary.strings) h << "<tr><td>" << esc(k) << "</td><td>" << esc(v) << "</td></tr>\n";
    for (const auto& [k, v] : runs[0].summary.numbers)
      h << "<tr><td>" << esc(k) << "</td><td>" << esc(runs[0].summary.str(k)) << "</td></tr>\n";
    h << "</table>\n";
  }

  // Curves.
  h << "<h2 id=\"curves\">Curves (Fig. 4 and Fig. 5)</h2>\n";
  std::string plot_error;
  const auto svgs = runs.empty() ? decltype(plots(runs, plot_error)){} : plots(runs, plot_error);
  if (!plot_error.empty()) {
    h << "<p class=\"note\">no curves: " << esc(plot_error) << "</p>\n";
    std::cerr << "explore: warning: report: no curves: " << plot_error << "\n";
  }
  int n_plots = 0;
  for (const auto& [name, svg] : svgs) {
    h << "<figure class=\"plot\" data-name=\"" << esc(name) << "\">\n"
      << inlineSvg(svg, "f" + std::to_string(n_plots) + "-") << "\n<figcaption>" << esc(name)
      << (name.find("fig4") != std::string::npos
              ? ": explored volume, traveled distance and the detector window's CPU and wall time"
              : ": sampling attempts, successful samples and duration per window")
      << "</figcaption>\n</figure>\n";
    ++n_plots;
  }

  // Final snapshots: the last top-down and oblique image of each run.
  h << "<h2 id=\"snapshots\">Final snapshots</h2>\n<div class=\"grid\">\n";
  int n_images = 0;
  for (const auto& r : runs)
    for (const char* view : {"topdown_", "oblique_"}) {
      const auto files = sortedFiles(r.dir / "snapshots", view, ".png");
      if (files.empty()) continue;
      const std::string alt = r.name + " " + files.back().stem().string();
      h << "<figure><img alt=\"" << esc(alt) << "\" src=\"data:image/png;base64," << base64(readFile(files.back()))
        << "\"><figcaption>" << esc(alt) << "</figcaption></figure>\n";
      ++n_images;
    }
  h << "</div>\n";
  if (n_images == 0) h << "<p class=\"note\">no snapshots in these runs</p>\n";

  // Time-lapses.
  h << "<h2 id=\"timelapse\">Time-lapse</h2>\n";
  int n_videos = 0;
  for (const auto& r : runs) {
    const fs::path v = r.dir / "timelapse.mp4";
    if (!fs::exists(v)) continue;
    ++n_videos;
    h << "<figure><figcaption>" << esc(r.name) << "</figcaption>";
    if (fs::file_size(v) <= kMaxInlineVideo)
      h << "<video controls muted preload=\"metadata\" src=\"data:video/mp4;base64," << base64(readFile(v))
        << "\"></video>";
    else  // relative to the report, as the run's own file
      h << "<a href=\"" << esc(fs::relative(fs::absolute(v), fs::absolute(out).parent_path()).string())
        << "\">timelapse.mp4</a> (" << fs::file_size(v) / (1 << 20) << " MB, not inlined)";
    h << "</figure>\n";
  }
  if (n_videos == 0) h << "<p>none (explore timelapse RUN makes one from a run's snapshots)</p>\n";

  // Each run's result line and config.
  h << "<h2 id=\"runs\">Runs and configs</h2>\n";
  for (const auto& r : runs) {
    const auto& s = r.summary;
    h << "<details class=\"run\"><summary><b>" << esc(r.name) << "</b>";
    if (r.has_summary)
      h << ": " << esc(s.str("status")) << " after " << num(s.num("sim_time_s"), 0) << " s, explored "
        << num(s.num("explored_volume_m3"), 0) << " m³ (coverage " << num(100 * s.num("coverage"), 1)
        << "%), traveled " << num(s.num("traveled_m"), 0) << " m";
    h << "</summary>\n";
    if (fs::exists(r.dir / "config.yaml"))
      h << "<p>config.yaml (the effective config; rerun with --config):</p><pre>"
        << esc(readFile(r.dir / "config.yaml")) << "</pre>\n";
    else
      h << "<p class=\"note\">no config.yaml</p>\n";
    if (fs::exists(r.dir / kRunKeyFile)) {
      const std::string key = readFile(r.dir / kRunKeyFile);
      h << "<p>run key " << esc(runKeyHash(key)) << " (" << kRunKeyFile << ", written by explore bench)</p>\n";
    }
    h << "</details>\n";
  }
  h << "</body>\n</html>\n";

  {
    std::ofstream f(out, std::ios::binary);
    f << h.str();
    if (!f) throw std::runtime_error("report: cannot write " + out.string());
  }
  std::cout << "report: " << out.string() << " (" << runs.size() << " run" << (runs.size() == 1 ? "" : "s")
            << ", " << n_plots << " plots, " << n_images << " snapshots, " << n_videos << " time-lapse"
            << (n_videos == 1 ? "" : "s") << ")\n";
  return 0;
}

}  // namespace

void addReport(CLI::App& app, int& rc) {
  auto opt = std::make_shared<ReportOptions>();
  auto* cmd = app.add_subcommand(
      "report", "Write one self-contained HTML page of a bench or run directory (tables, curves, snapshots, configs)");
  cmd->add_option("dir", opt->dir, "bench directory (with runs/) or run directory")->required();
  cmd->add_option("--out", opt->out, "HTML file to write (default: DIR/report.html)");
  cmd->callback([opt, &rc] {
    try {
      rc = runReport(*opt);
    } catch (const std::exception& e) {
      std::cerr << "explore: error: " << e.what() << "\n";
      rc = 1;
    }
  });
}

}  // namespace explore::cli
