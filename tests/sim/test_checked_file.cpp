// Checked files: a failed write names the file and the OS's reason, and an append
// file stays valid up to its last whole record; atomic files are whole or absent.
#include "sim/checked_file.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace explore {
namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("explore_checked_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return (d / name).string();
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CheckedFile, FullDeviceIsAnErrorNamingFileAndReason) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  AppendFile f("/dev/full");
  try {
    f.write("a,b\n");
    FAIL() << "a write to /dev/full succeeded";
  } catch (const FileWriteError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
  EXPECT_THROW(f.write("x\n"), FileWriteError);  // no writes after a failure
}

TEST(CheckedFile, FailedWriteLeavesWholeRecords) {
  const std::string path = scratch("limited.csv");
  // In a child: the file-size limit (what a full disk looks like to one file) must not
  // touch the test process.
  const pid_t pid = fork();
  if (pid == 0) {
    signal(SIGXFSZ, SIG_IGN);
    struct rlimit rl {};
    rl.rlim_cur = rl.rlim_max = 1000;
    setrlimit(RLIMIT_FSIZE, &rl);
    try {
      AppendFile f(path);
      for (int i = 0; i < 1000; ++i) f.write("row " + std::to_string(i) + ",0123456789abcdef\n");
    } catch (const FileWriteError& e) {
      _exit(std::string(e.what()).find("File too large") != std::string::npos ? 0 : 2);
    }
    _exit(3);
  }
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 0);
  const std::string text = readFile(path);
  ASSERT_FALSE(text.empty());
  EXPECT_LE(text.size(), 1000u);
  EXPECT_EQ(text.back(), '\n') << "the file ends inside a record";
}

TEST(CheckedFile, AtomicFileIsWholeOrAbsent) {
  const std::string path = scratch("summary.json");
  writeFileAtomically(path, "{}\n");
  EXPECT_EQ(readFile(path), "{}\n");
  writeFileAtomically(path, "{\"a\": 1}\n");
  EXPECT_EQ(readFile(path), "{\"a\": 1}\n");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  try {
    writeFileAtomically("/nonexistent-dir/summary.json", "{}");
    FAIL();
  } catch (const FileWriteError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/summary.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace explore
