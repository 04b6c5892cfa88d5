#pragma once
// The bench's Table I beside the paper's: for each world, the paper's DSVP and Ada
// columns (tools/data/paper_table1.csv), ours with mean and a 95% confidence
// interval over seeds, and the ratios to DSVP side by side, plus the successful-
// sampling-rate ratio. Ablations (ada-window, ada-sampling) are extra columns.
#include "sim/bench_table.hpp"

#include <string>
#include <vector>

namespace explore {

struct PaperRow {
  std::string world;     // our world standing in for the paper's scene
  std::string scene;     // indoor | forest | garage
  std::string detector;  // ada | dsvp
  double efficiency = 0, volume = 0, traveled = 0, attempts = 0, successes = 0, window_s = 0;
};

// Reads the CSV (lines starting with '#' are comments). Throws BenchError naming the file.
std::vector<PaperRow> readPaperTable(const std::string& path);

// Mean and the half-width of its two-sided 95% confidence interval (Student's t,
// n - 1 degrees of freedom; 0 for n < 2). NaNs are ignored.
struct MeanCi {
  double mean = 0.0;
  double half = 0.0;
  int n = 0;
};
MeanCi meanCi(const std::vector<double>& values);
// The 97.5% quantile of Student's t with `dof` degrees of freedom.
double studentT975(int dof);

// The comparison as Markdown: one table per world that has runs.
std::string paperComparisonMarkdown(const std::vector<RunSummary>& runs, const std::vector<PaperRow>& paper,
                                    const std::vector<std::string>& world_order = {});

}  // namespace explore
