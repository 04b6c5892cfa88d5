// `explore world-info`: figures on success, one error line and exit 1 on bad input.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace {

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr
};

Result run(const std::string& args) {
  const std::string cmd = std::string(EXPLORE_BINARY_DIR "/tools/explore world-info ") + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), static_cast<int>(buf.size()), p)) r.output += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const std::string kData = EXPLORE_SOURCE_DIR "/tests/data/worlds/";

TEST(WorldInfo, PrintsTheFiguresOfAWorld) {
  const Result r = run(kData + "tiny.yaml");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("world:          tiny"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("triangles:      52"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("explore bounds: [-10.00, -10.00, -1.00] .. [10.00, 10.00, 4.00]"), std::string::npos);
  EXPECT_NE(r.output.find("start:          [0.00, 0.00, 0.00] yaw 90.00 deg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ground truth:"), std::string::npos);
  EXPECT_NE(r.output.find("surface area:"), std::string::npos);
}

TEST(WorldInfo, BadFileGivesOneErrorLineAndExitOne) {
  const Result r = run(kData + "bad_box_size.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.output, "explore: error: " + kData + "bad_box_size.yaml: item 3 (box): key 'size': must be positive, got -2\n");
}

TEST(WorldInfo, MissingWorldNameFails) {
  const Result r = run("no_such_world");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("explore: error: "), std::string::npos);
  EXPECT_NE(r.output.find("unknown world 'no_such_world'; the shipped worlds are corridor, decks, forest, garage, "
                          "hillside, office"),
            std::string::npos)
      << r.output;
}

TEST(WorldInfo, WorldArgumentIsRequired) {
  const Result r = run("");
  EXPECT_NE(r.code, 0);
}

}  // namespace
