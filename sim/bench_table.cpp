// Table I aggregation of bench runs, and the small summary.json reader it needs.
#include "sim/bench_table.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace explore {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A tiny recursive-descent reader for a flat JSON object. It accepts what
// `explore run` writes (and NaN/Infinity, which some writers emit) and skips
// nested objects and arrays.
class FlatJson {
 public:
  FlatJson(const std::string& text, const std::string& path) : s_(text), path_(path) {}

  RunSummary parse() {
    RunSummary r;
    r.path = path_;
    ws();
    expect('{');
    ws();
    if (peek() == '}') {
      ++i_;
      return r;
    }
    for (;;) {
      ws();
      const std::string key = string();
      ws();
      expect(':');
      ws();
      value(key, r);
      ws();
      if (peek() == ',') {
        ++i_;
        continue;
      }
      expect('}');
      break;
    }
    ws();
    if (i_ != s_.size()) fail("trailing characters after the object");
    return r;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw BenchError(path_ + ": invalid JSON at byte " + std::to_string(i_) + ": " + what);
  }
  char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  void ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++i_;
  }
  std::string string() {
    expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c == '\\') {
        if (i_ >= s_.size()) fail("unterminated escape");
        const char e = s_[i_++];
        switch (e) {
          case 'n': c = '\n'; break;
          case 't': c = '\t'; break;
          case 'r': c = '\r'; break;
          case 'b': c = '\b'; break;
          case 'f': c = '\f'; break;
          case 'u': {
            if (i_ + 4 > s_.size()) fail("short \\u escape");
            const long code = std::strtol(s_.substr(i_, 4).c_str(), nullptr, 16);
            i_ += 4;
            c = code < 128 ? static_cast<char>(code) : '?';
            break;
          }
          default: c = e;  // \" \\ \/
        }
      }
      out.push_back(c);
    }
    expect('"');
    return out;
  }
  void skipNested() {
    int depth = 0;
    do {
      const char c = peek();
      if (c == '\0') fail("unterminated nested value");
      if (c == '"') {
        string();
        continue;
      }
      if (c == '{' || c == '[') ++depth;
      if (c == '}' || c == ']') --depth;
      ++i_;
    } while (depth > 0);
  }
  bool word(const char* w) {
    const std::size_t n = std::char_traits<char>::length(w);
    if (s_.compare(i_, n, w) != 0) return false;
    i_ += n;
    return true;
  }
  void value(const std::string& key, RunSummary& r) {
    const char c = peek();
    if (c == '"') {
      r.strings[key] = string();
    } else if (c == '{' || c == '[') {
      skipNested();
    } else if (word("true")) {
      r.numbers[key] = 1.0;
    } else if (word("false")) {
      r.numbers[key] = 0.0;
    } else if (word("null")) {
      r.numbers[key] = kNaN;
    } else {
      const char* begin = s_.c_str() + i_;
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      if (end == begin) fail("bad value of key '" + key + "'");
      i_ += static_cast<std::size_t>(end - begin);
      r.numbers[key] = v;
    }
  }

  const std::string& s_;
  std::string path_;
  std::size_t i_ = 0;
};

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

std::string RunSummary::str(const std::string& key) const {
  const auto it = strings.find(key);
  if (it != strings.end()) return it->second;
  const auto nt = numbers.find(key);  // e.g. a seed written as a number
  if (nt != numbers.end()) {
    std::ostringstream o;
    o << nt->second;
    return o.str();
  }
  return "";
}

double RunSummary::num(const std::string& key) const {
  const auto it = numbers.find(key);
  return it == numbers.end() ? kNaN : it->second;
}

RunSummary parseSummaryJson(const std::string& text, const std::string& path) {
  return FlatJson(text, path).parse();
}

RunSummary readSummaryJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw BenchError(path + ": cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseSummaryJson(ss.str(), path);
}

bool runComplete(const std::string& run_dir) {
  const std::string path = run_dir + "/summary.json";
  if (!std::filesystem::exists(path)) return false;
  try {
    const std::string status = readSummaryJson(path).str("status");
    return status == "timeout" || status == "complete" || status == "stuck";  // stuck: ended by the planner
  } catch (const BenchError&) {
    return false;  // a half-written summary: the run is redone
  }
}

MeanStd meanStd(const std::vector<double>& values) {
  MeanStd m;
  double sum = 0.0;
  for (double v : values)
    if (std::isfinite(v)) {
      sum += v;
      ++m.n;
    }
  if (m.n == 0) {
    m.mean = m.std = kNaN;
    return m;
  }
  m.mean = sum / m.n;
  double ss = 0.0;
  for (double v : values)
    if (std::isfinite(v)) ss += (v - m.mean) * (v - m.mean);
  m.std = m.n > 1 ? std::sqrt(ss / (m.n - 1)) : 0.0;
  return m;
}

const std::vector<TableColumn>& tableColumns() {
  static const std::vector<TableColumn> cols = {
      {"efficiency_m3_per_s", "efficiency (m^3/s)", 2},
      {"explored_volume_m3", "volume (m^3)", 0},
      {"traveled_m", "distance (m)", 0},
      {"mean_attempts_per_window", "sampling attempts / window", 0},
      {"mean_successes_per_window", "successful samples / window", 1},
      {"mean_window_ms", "window duration (ms)", 2},
  };
  return cols;
}

BenchTable makeBenchTable(const std::vector<RunSummary>& runs,
                          const std::vector<std::string>& world_order, const PlannedRuns& planned) {
  std::map<std::pair<std::string, std::string>, std::vector<const RunSummary*>> groups;
  for (const auto& r : runs) groups[{r.str("world"), r.str("detector")}].push_back(&r);
  for (const auto& p : planned) groups[p.first];  // a cell none of whose runs is complete
  const auto& cols = tableColumns();
  BenchTable t;
  for (const auto& [key, members] : groups) {
    TableRow row;
    row.world = key.first;
    row.detector = key.second;
    row.runs = static_cast<int>(members.size());
    const auto pl = planned.find(key);
    row.planned = pl == planned.end() ? 0 : pl->second;
    for (const auto& c : cols) {
      std::vector<double> v;
      for (const auto* m : members) v.push_back(m->num(c.key));
      row.cells.push_back(meanStd(v));
    }
    t.rows.push_back(std::move(row));
  }
  auto rank = [&](const std::string& w) {
    const auto it = std::find(world_order.begin(), world_order.end(), w);
    return static_cast<std::size_t>(it - world_order.begin());
  };
  std::stable_sort(t.rows.begin(), t.rows.end(), [&](const TableRow& a, const TableRow& b) {
    if (rank(a.world) != rank(b.world)) return rank(a.world) < rank(b.world);
    if (a.world != b.world) return a.world < b.world;
    // DSVP first, as in the paper's table.
    const bool ad = a.detector == "dsvp", bd = b.detector == "dsvp";
    if (ad != bd) return ad;
    return a.detector < b.detector;
  });
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const TableRow& a = t.rows[i];
    if (a.detector != "ada" || a.runs == 0) continue;
    for (const auto& d : t.rows) {
      if (d.world != a.world || d.detector != "dsvp" || d.runs == 0) continue;
      RatioRow rr;
      rr.world = a.world;
      for (std::size_t c = 0; c < cols.size(); ++c) {
        const double den = d.cells[c].mean;
        rr.ratios.push_back(den != 0.0 && std::isfinite(den) ? a.cells[c].mean / den : kNaN);
      }
      t.ratios.push_back(rr);
    }
  }
  std::stable_sort(t.ratios.begin(), t.ratios.end(), [&](const RatioRow& a, const RatioRow& b) {
    return rank(a.world) != rank(b.world) ? rank(a.world) < rank(b.world) : a.world < b.world;
  });
  return t;
}

std::string tableMarkdown(const BenchTable& t) {
  const auto& cols = tableColumns();
  std::ostringstream o;
  o << "| world | detector | runs |";
  for (const auto& c : cols) o << " " << c.header << " |";
  o << "\n|---|---|---|";
  for (std::size_t i = 0; i < cols.size(); ++i) o << "---|";
  o << "\n";
  for (const auto& r : t.rows) {
    o << "| " << r.world << " | " << r.detector << " | " << r.runs;
    if (r.planned > r.runs) o << " of " << r.planned;  // some runs of the cell are not complete
    o << " |";
    for (std::size_t c = 0; c < cols.size(); ++c)
      o << " " << fmt(r.cells[c].mean, cols[c].decimals) << " +- "
        << fmt(r.cells[c].std, cols[c].decimals) << " |";
    o << "\n";
  }
  if (!t.ratios.empty()) {
    o << "\nRatio Ada / DSVP (of the means):\n\n| world |";
    for (const auto& c : cols) o << " " << c.header << " |";
    o << "\n|---|";
    for (std::size_t i = 0; i < cols.size(); ++i) o << "---|";
    o << "\n";
    for (const auto& r : t.ratios) {
      o << "| " << r.world << " |";
      for (double v : r.ratios) o << " " << fmt(v, 3) << " |";
      o << "\n";
    }
  }
  return o.str();
}

std::string tableCsv(const BenchTable& t) {
  const auto& cols = tableColumns();
  std::ostringstream o;
  o << "world,detector,runs";
  for (const auto& c : cols) o << "," << c.key << "_mean," << c.key << "_std";
  o << ",runs_planned\n";  // last, so that the columns before it keep their places
  auto full = [](double v) {
    if (!std::isfinite(v)) return std::string("nan");
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return std::string(buf);
  };
  for (const auto& r : t.rows) {
    o << r.world << "," << r.detector << "," << r.runs;
    for (const auto& cell : r.cells) o << "," << full(cell.mean) << "," << full(cell.std);
    o << "," << std::max(r.planned, r.runs) << "\n";
  }
  for (const auto& r : t.ratios) {
    o << r.world << ",ada/dsvp,";
    for (double v : r.ratios) o << "," << full(v) << ",";
    o << ",\n";
  }
  return o.str();
}

}  // namespace explore
