// Table I beside the paper: the confidence interval, the paper's data file, and the
// comparison on hand-made runs with known ratios.
#include "sim/paper_table.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace explore {
namespace {

RunSummary run(const std::string& world, const std::string& det, double attempts, double successes, double ms) {
  RunSummary r;
  r.strings = {{"world", world}, {"detector", det}, {"status", "timeout"}};
  r.numbers = {{"efficiency_m3_per_s", 5.0},        {"explored_volume_m3", 9000.0},
               {"traveled_m", 2000.0},              {"mean_attempts_per_window", attempts},
               {"mean_successes_per_window", successes}, {"mean_window_ms", ms},
               {"mean_window_cpu_ms", ms / 2}};
  return r;
}

TEST(PaperTable, MeanAndStudentInterval) {
  const MeanCi c = meanCi({1.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(c.mean, 2.0);
  EXPECT_NEAR(c.half, 4.303 / std::sqrt(3.0), 1e-12);  // t(0.975, 2) x s / sqrt(n), s = 1
  EXPECT_EQ(c.n, 3);
  EXPECT_DOUBLE_EQ(meanCi({7.0}).half, 0.0);
  EXPECT_DOUBLE_EQ(studentT975(9), 2.262);
  EXPECT_DOUBLE_EQ(studentT975(1000), 1.96);
}

TEST(PaperTable, TheRepositorysCopyOfTableOne) {
  const auto rows = readPaperTable(std::string(EXPLORE_SOURCE_DIR) + "/tools/data/paper_table1.csv");
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0].world, "corridor");
  EXPECT_EQ(rows[0].scene, "indoor");
  EXPECT_EQ(rows[0].detector, "dsvp");
  EXPECT_DOUBLE_EQ(rows[0].attempts, 89062);
  EXPECT_DOUBLE_EQ(rows[5].window_s, 0.18);
  EXPECT_THROW(readPaperTable("/nonexistent/table.csv"), BenchError);
}

TEST(PaperTable, ComparisonHasPaperAndOurRatiosSideBySide) {
  const auto paper = readPaperTable(std::string(EXPLORE_SOURCE_DIR) + "/tools/data/paper_table1.csv");
  const std::vector<RunSummary> runs = {run("corridor", "dsvp", 1000, 100, 10), run("corridor", "dsvp", 3000, 100, 30),
                                        run("corridor", "ada", 1000, 50, 5), run("corridor", "ada-window", 500, 50, 4)};
  const std::string md = paperComparisonMarkdown(runs, paper, {"corridor"});
  EXPECT_NE(md.find("## corridor (paper: indoor)"), std::string::npos) << md;
  // Paper window time 0.29 / 0.64 s, ours 5 / 20 ms; attempts 61943 / 89062, ours 1000 / 2000.
  EXPECT_NE(md.find("| window wall time (ms) | 640.00 | 290.00 | 0.45 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| attempts / window | 89062 | 61943 | 0.70 | 2000 ± 12706 | 1000 (n=1) | 500 (n=1) | 0.50 | 0.25 |"),
            std::string::npos)
      << md;
  // Success rate: paper (41/61943) / (83/89062) = 0.71; ours (50/1000) / (100/2000) = 1.00.
  EXPECT_NE(md.find("| success rate (%) | 0.093 | 0.066 | 0.71 | 5.000 | 5.000 | 10.000 | 1.00 | 2.00 |"),
            std::string::npos)
      << md;
}

}  // namespace
}  // namespace explore
