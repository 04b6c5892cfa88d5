#include "sim/paper_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace explore {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');) out.push_back(cell);
  return out;
}

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string fmtCi(const MeanCi& m, int decimals) {
  if (m.n == 0) return "-";
  if (m.n < 2) return fmt(m.mean, decimals) + " (n=1)";
  return fmt(m.mean, decimals) + " ± " + fmt(m.half, decimals);
}

std::string ratio(double a, double b) { return std::isfinite(a) && std::isfinite(b) && b != 0 ? fmt(a / b, 2) : "-"; }

// One compared quantity: how ours is read from a run, and the paper's value.
struct Metric {
  std::string name;
  int decimals;
  double (*ours)(const RunSummary&);
  double (*paper)(const PaperRow&);
};

const std::vector<Metric>& metrics() {
  static const std::vector<Metric> m = {
      {"efficiency (m^3/s)", 2, [](const RunSummary& r) { return r.num("efficiency_m3_per_s"); },
       [](const PaperRow& p) { return p.efficiency; }},
      {"explored volume (m^3)", 0, [](const RunSummary& r) { return r.num("explored_volume_m3"); },
       [](const PaperRow& p) { return p.volume; }},
      {"distance (m)", 0, [](const RunSummary& r) { return r.num("traveled_m"); },
       [](const PaperRow& p) { return p.traveled; }},
      {"attempts / window", 0, [](const RunSummary& r) { return r.num("mean_attempts_per_window"); },
       [](const PaperRow& p) { return p.attempts; }},
      {"successes / window", 1, [](const RunSummary& r) { return r.num("mean_successes_per_window"); },
       [](const PaperRow& p) { return p.successes; }},
      {"window wall time (ms)", 2, [](const RunSummary& r) { return r.num("mean_window_ms"); },
       [](const PaperRow& p) { return 1000.0 * p.window_s; }},
      {"window CPU time (ms)", 2, [](const RunSummary& r) { return r.num("mean_window_cpu_ms"); },
       [](const PaperRow&) { return kNaN; }},
  };
  return m;
}

}  // namespace

double studentT975(int dof) {
  static const double t[] = {0,      12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                             2.201, 2.179,  2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                             2.080, 2.074,  2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return kNaN;
  if (dof <= 30) return t[dof];
  return dof <= 60 ? 2.000 : 1.960;  // 2.000 at 60 dof; the normal quantile beyond
}

MeanCi meanCi(const std::vector<double>& values) {
  const MeanStd ms = meanStd(values);
  MeanCi c;
  c.mean = ms.mean;
  c.n = ms.n;
  c.half = ms.n >= 2 ? studentT975(ms.n - 1) * ms.std / std::sqrt(double(ms.n)) : 0.0;
  return c;
}

std::vector<PaperRow> readPaperTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw BenchError(path + ": cannot read the paper's Table I");
  std::vector<PaperRow> rows;
  std::string line;
  bool header = true;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    const auto c = splitCsv(line);
    if (c.size() != 9) throw BenchError(path + ":" + std::to_string(lineno) + ": expected 9 columns");
    PaperRow r;
    r.world = c[0];
    r.scene = c[1];
    r.detector = c[2];
    try {
      r.efficiency = std::stod(c[3]);
      r.volume = std::stod(c[4]);
      r.traveled = std::stod(c[5]);
      r.attempts = std::stod(c[6]);
      r.successes = std::stod(c[7]);
      r.window_s = std::stod(c[8]);
    } catch (const std::exception&) {
      throw BenchError(path + ":" + std::to_string(lineno) + ": not a number");
    }
    rows.push_back(r);
  }
  return rows;
}

std::string paperComparisonMarkdown(const std::vector<RunSummary>& runs, const std::vector<PaperRow>& paper,
                                    const std::vector<std::string>& world_order) {
  // Runs by world, then detector.
  std::map<std::string, std::map<std::string, std::vector<const RunSummary*>>> by;
  for (const RunSummary& r : runs) by[r.str("world")][r.str("detector")].push_back(&r);
  std::vector<std::string> worlds;
  for (const std::string& w : world_order)
    if (by.count(w)) worlds.push_back(w);
  for (const auto& [w, d] : by)
    if (std::find(worlds.begin(), worlds.end(), w) == worlds.end()) worlds.push_back(w);

  std::ostringstream md;
  md << "Mean ± half-width of the 95% confidence interval over seeds (Student's t). Ratios are of\n"
        "means, each detector to DSVP. Success rate = successes / attempts per window.\n";
  for (const std::string& w : worlds) {
    const auto& dets = by[w];
    const PaperRow* pd = nullptr;
    const PaperRow* pa = nullptr;
    for (const PaperRow& p : paper)
      if (p.world == w) (p.detector == "dsvp" ? pd : pa) = &p;
    // Our detectors: dsvp, ada, then the others (ablations) by name.
    std::vector<std::string> ours;
    for (const char* d : {"dsvp", "ada"})
      if (dets.count(d)) ours.push_back(d);
    for (const auto& [d, v] : dets)
      if (d != "dsvp" && d != "ada") ours.push_back(d);

    md << "\n## " << w;
    if (pd) md << " (paper: " << pd->scene << ")";
    md << "\n\n| quantity | paper DSVP | paper Ada | paper Ada/DSVP |";
    for (const std::string& d : ours) md << " ours " << d << " (n=" << dets.at(d).size() << ") |";
    for (const std::string& d : ours)
      if (d != "dsvp") md << " ours " << d << "/DSVP |";
    md << "\n|---|---|---|---|";
    for (std::size_t i = 0; i < ours.size(); ++i) md << "---|";
    for (const std::string& d : ours)
      if (d != "dsvp") md << "---|";
    md << "\n";

    auto values = [&](const std::string& d, double (*f)(const RunSummary&)) {
      std::vector<double> v;
      for (const RunSummary* r : dets.at(d)) v.push_back(f(*r));
      return v;
    };
    auto row = [&](const std::string& name, int dec, double paper_d, double paper_a,
                   const std::map<std::string, MeanCi>& cells) {
      md << "| " << name << " | " << fmt(paper_d, dec) << " | " << fmt(paper_a, dec) << " | "
         << ratio(paper_a, paper_d) << " |";
      for (const std::string& d : ours) md << " " << fmtCi(cells.at(d), dec) << " |";
      const double base = cells.count("dsvp") ? cells.at("dsvp").mean : kNaN;
      for (const std::string& d : ours)
        if (d != "dsvp") md << " " << ratio(cells.at(d).mean, base) << " |";
      md << "\n";
    };
    for (const Metric& m : metrics()) {
      std::map<std::string, MeanCi> cells;
      for (const std::string& d : ours) cells[d] = meanCi(values(d, m.ours));
      row(m.name, m.decimals, pd ? m.paper(*pd) : kNaN, pa ? m.paper(*pa) : kNaN, cells);
    }
    // Success rate: of the mean counts (as the paper's columns give them).
    std::map<std::string, MeanCi> rate;
    for (const std::string& d : ours) {
      const double s = meanStd(values(d, [](const RunSummary& r) { return r.num("mean_successes_per_window"); })).mean;
      const double a = meanStd(values(d, [](const RunSummary& r) { return r.num("mean_attempts_per_window"); })).mean;
      MeanCi c;
      c.mean = a > 0 ? 100.0 * s / a : kNaN;
      c.n = 1;
      rate[d] = c;
    }
    auto prate = [](const PaperRow* p) { return p && p->attempts > 0 ? 100.0 * p->successes / p->attempts : kNaN; };
    md << "| success rate (%) | " << fmt(prate(pd), 3) << " | " << fmt(prate(pa), 3) << " | "
       << ratio(prate(pa), prate(pd)) << " |";
    for (const std::string& d : ours) md << " " << fmt(rate[d].mean, 3) << " |";
    for (const std::string& d : ours)
      if (d != "dsvp") md << " " << ratio(rate[d].mean, rate.count("dsvp") ? rate["dsvp"].mean : kNaN) << " |";
    md << "\n";
  }
  return md.str();
}

}  // namespace explore
