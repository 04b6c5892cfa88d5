#pragma once
// The bench's aggregation, as in the paper's Table I: per world x detector, the
// mean +- std over seeds of each run's summary.json, and the Ada/DSVP ratios.
// Kept apart from the process handling of `explore bench` so that it is testable.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace explore {

// A flat JSON object of numbers and strings, as `explore run` writes summary.json.
struct RunSummary {
  std::string path;                        // the file it was read from
  std::map<std::string, double> numbers;   // numbers (true/false as 1/0, null and NaN as NaN)
  std::map<std::string, std::string> strings;

  std::string str(const std::string& key) const;   // "" when absent
  double num(const std::string& key) const;        // NaN when absent
};

class BenchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses a flat JSON object (nested values are skipped). Throws BenchError naming the file.
RunSummary parseSummaryJson(const std::string& text, const std::string& path = "summary.json");
RunSummary readSummaryJson(const std::string& path);

// A run directory is complete when its summary.json says status timeout or complete.
bool runComplete(const std::string& run_dir);

struct MeanStd {
  double mean = 0.0;
  double std = 0.0;  // sample standard deviation (n - 1); 0 for a single run
  int n = 0;         // runs that had the value
};
MeanStd meanStd(const std::vector<double>& values);  // NaNs are ignored

// One column of Table I: its header, unit and summary.json key.
struct TableColumn {
  std::string key;     // summary.json key
  std::string header;  // e.g. "efficiency (m^3/s)"
  int decimals;
};
const std::vector<TableColumn>& tableColumns();

struct TableRow {
  std::string world;
  std::string detector;
  int runs = 0;                // complete runs, the ones tabled
  int planned = 0;             // runs the bench asked for (0: not known, taken as `runs`)
  std::vector<MeanStd> cells;  // one per tableColumns()
};

struct RatioRow {
  std::string world;
  std::vector<double> ratios;  // Ada mean / DSVP mean, per tableColumns() (NaN when undefined)
};

struct BenchTable {
  std::vector<TableRow> rows;      // sorted by world (in `world_order`, then by name), then detector
  std::vector<RatioRow> ratios;    // worlds that have both ada and dsvp
};

// Groups summaries by (world, detector). `world_order` sorts worlds (others follow by name).
// `planned` holds the runs asked for per (world, detector), so that the table says how
// many of each cell are complete; a planned cell without any complete run gets a row too.
using PlannedRuns = std::map<std::pair<std::string, std::string>, int>;
BenchTable makeBenchTable(const std::vector<RunSummary>& runs,
                          const std::vector<std::string>& world_order = {},
                          const PlannedRuns& planned = {});

std::string tableMarkdown(const BenchTable& table);
std::string tableCsv(const BenchTable& table);

}  // namespace explore
