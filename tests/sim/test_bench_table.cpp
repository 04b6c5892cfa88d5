// Table I aggregation: analytic cases, the fixture runs, and the flat JSON reader.
#include "sim/bench_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace explore {
namespace {

const std::string kRuns = std::string(EXPLORE_SOURCE_DIR) + "/tests/data/runs";

RunSummary summary(const std::string& world, const std::string& det, double eff, double vol) {
  RunSummary r;
  r.strings = {{"world", world}, {"detector", det}, {"status", "timeout"}};
  r.numbers = {{"efficiency_m3_per_s", eff}, {"explored_volume_m3", vol}};
  return r;
}

TEST(BenchTable, MeanAndSampleStd) {
  const MeanStd m = meanStd({1.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(m.mean, 2.0);
  EXPECT_DOUBLE_EQ(m.std, 1.0);
  EXPECT_EQ(m.n, 3);
  EXPECT_DOUBLE_EQ(meanStd({5.0}).std, 0.0);
  EXPECT_EQ(meanStd({NAN, 4.0}).n, 1);
  EXPECT_TRUE(std::isnan(meanStd({}).mean));
}

TEST(BenchTable, GroupsByWorldAndDetectorWithRatios) {
  const std::vector<RunSummary> runs = {
      summary("forest", "ada", 2.0, 20.0), summary("forest", "dsvp", 4.0, 40.0),
      summary("corridor", "ada", 1.0, 10.0), summary("corridor", "ada", 3.0, 30.0),
      summary("corridor", "dsvp", 4.0, 50.0)};
  const BenchTable t = makeBenchTable(runs, {"corridor", "forest"});
  ASSERT_EQ(t.rows.size(), 4u);
  EXPECT_EQ(t.rows[0].world, "corridor");
  EXPECT_EQ(t.rows[0].detector, "dsvp");  // DSVP first, as in the paper
  EXPECT_EQ(t.rows[1].detector, "ada");
  EXPECT_EQ(t.rows[1].runs, 2);
  EXPECT_DOUBLE_EQ(t.rows[1].cells[0].mean, 2.0);
  EXPECT_DOUBLE_EQ(t.rows[1].cells[0].std, std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(t.rows[1].cells[1].mean, 20.0);
  EXPECT_EQ(t.rows[1].cells[2].n, 0);  // no distance in these summaries
  ASSERT_EQ(t.ratios.size(), 2u);
  EXPECT_EQ(t.ratios[0].world, "corridor");
  EXPECT_DOUBLE_EQ(t.ratios[0].ratios[0], 0.5);
  EXPECT_DOUBLE_EQ(t.ratios[0].ratios[1], 0.4);
  EXPECT_DOUBLE_EQ(t.ratios[1].ratios[0], 0.5);
  const std::string md = tableMarkdown(t);
  EXPECT_NE(md.find("| corridor | ada | 2 | 2.00 +- 1.41 | 20 +- 14 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Ratio Ada / DSVP"), std::string::npos);
  const std::string csv = tableCsv(t);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "world,detector,runs,efficiency_m3_per_s_mean,efficiency_m3_per_s_std,"
            "explored_volume_m3_mean,explored_volume_m3_std,traveled_m_mean,traveled_m_std,"
            "mean_attempts_per_window_mean,mean_attempts_per_window_std,"
            "mean_successes_per_window_mean,mean_successes_per_window_std,"
            "mean_window_ms_mean,mean_window_ms_std,runs_planned");
  EXPECT_NE(csv.find("corridor,ada,2,2,1.414213562,20,14.14213562,nan,nan"), std::string::npos) << csv;
}

// A bench that asked for more runs than are complete says so per cell, and a cell
// with no complete run is still a row (and takes no part in a ratio).
TEST(BenchTable, PlannedRunsSayHowManyOfEachCellAreComplete) {
  const std::vector<RunSummary> runs = {summary("corridor", "ada", 1.0, 10.0),
                                        summary("corridor", "dsvp", 2.0, 20.0),
                                        summary("corridor", "dsvp", 4.0, 40.0)};
  const BenchTable t = makeBenchTable(
      runs, {"corridor"},
      {{{"corridor", "ada"}, 2}, {{"corridor", "dsvp"}, 2}, {{"forest", "ada"}, 2}});
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0].detector, "dsvp");
  EXPECT_EQ(t.rows[0].runs, 2);
  EXPECT_EQ(t.rows[1].runs, 1);
  EXPECT_EQ(t.rows[1].planned, 2);
  EXPECT_EQ(t.rows[2].world, "forest");
  EXPECT_EQ(t.rows[2].runs, 0);
  EXPECT_TRUE(std::isnan(t.rows[2].cells[0].mean));
  ASSERT_EQ(t.ratios.size(), 1u);
  EXPECT_EQ(t.ratios[0].world, "corridor");
  const std::string md = tableMarkdown(t);
  EXPECT_NE(md.find("| corridor | dsvp | 2 | 3.00 +- 1.41 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| corridor | ada | 1 of 2 | 1.00 +- 0.00 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| forest | ada | 0 of 2 | nan +- nan |"), std::string::npos) << md;
  const std::string csv = tableCsv(t);
  EXPECT_NE(csv.find("\ncorridor,ada,1,1,0,10,0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("nan,nan,2\nforest,ada,0,nan,nan,"), std::string::npos) << csv;
}

TEST(BenchTable, FixtureTableIsTheMeanOfTheSummaries) {
  std::vector<RunSummary> runs;
  for (const char* d : {"corridor-ada-seed1", "corridor-ada-seed2", "corridor-dsvp-seed1",
                        "corridor-dsvp-seed2"}) {
    ASSERT_TRUE(runComplete(kRuns + "/" + d));
    runs.push_back(readSummaryJson(kRuns + "/" + d + "/summary.json"));
  }
  const BenchTable t = makeBenchTable(runs);
  ASSERT_EQ(t.rows.size(), 2u);
  for (const auto& row : t.rows) {
    const int base = row.detector == "ada" ? 0 : 2;
    for (std::size_t c = 0; c < tableColumns().size(); ++c) {
      const double a = runs[base].num(tableColumns()[c].key);
      const double b = runs[base + 1].num(tableColumns()[c].key);
      EXPECT_DOUBLE_EQ(row.cells[c].mean, (a + b) / 2) << tableColumns()[c].key;
      EXPECT_NEAR(row.cells[c].std, std::abs(a - b) / std::sqrt(2.0), 1e-9);
    }
  }
  ASSERT_EQ(t.ratios.size(), 1u);
  EXPECT_LT(t.ratios[0].ratios[5], 1.0);  // the fixture's Ada windows are faster
}

TEST(BenchTable, FlatJsonReader) {
  const RunSummary r = parseSummaryJson(
      R"({"world": "gar\"age", "seed": 3, "v": -1.5e2, "ok": true, "x": null, "n": NaN,
          "nested": {"a": [1, 2, "}"]}, "after": 7})");
  EXPECT_EQ(r.str("world"), "gar\"age");
  EXPECT_EQ(r.str("seed"), "3");
  EXPECT_DOUBLE_EQ(r.num("v"), -150.0);
  EXPECT_DOUBLE_EQ(r.num("ok"), 1.0);
  EXPECT_TRUE(std::isnan(r.num("x")));
  EXPECT_TRUE(std::isnan(r.num("n")));
  EXPECT_DOUBLE_EQ(r.num("after"), 7.0);
  EXPECT_TRUE(std::isnan(r.num("missing")));
  EXPECT_EQ(r.str("missing"), "");
  EXPECT_TRUE(parseSummaryJson("{}").numbers.empty());
  for (const char* bad : {"", "[1]", "{\"a\": }", "{\"a\": 1", "{\"a\" 1}", "{\"a\": 1} x"})
    EXPECT_THROW(parseSummaryJson(bad, "s.json"), BenchError) << bad;
  try {
    parseSummaryJson("{\"a\": oops}", "dir/summary.json");
  } catch (const BenchError& e) {
    EXPECT_NE(std::string(e.what()).find("dir/summary.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("'a'"), std::string::npos);
  }
  EXPECT_THROW(readSummaryJson("/nonexistent/summary.json"), BenchError);
  EXPECT_FALSE(runComplete("/nonexistent"));
}

}  // namespace
}  // namespace explore
