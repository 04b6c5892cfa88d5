// tools/rooms.py on hand-written trajectories: a room counts once the robot's centre is
// 0.3 m past its inner wall faces; the corridor and a doorway do not count.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kRooms = std::string(EXPLORE_SOURCE_DIR) + "/tools/rooms.py";

std::string output(const std::string& cmd) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen((cmd + " 2>&1").c_str(), "r"), pclose);
  if (!p) return out;
  std::array<char, 512> buf{};
  while (fgets(buf.data(), buf.size(), p.get()) != nullptr) out += buf.data();
  return out;
}

fs::path runDir(const std::string& name, const std::vector<std::pair<double, double>>& xy) {
  const fs::path d = fs::path(testing::TempDir()) / ("explore_rooms_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  std::ofstream f(d / "trajectory.csv");
  f << "time_s,x,y,z,roll,pitch,yaw\n";
  double t = 0.0;
  for (const auto& [x, y] : xy) f << (t += 0.2) << "," << x << "," << y << ",0.45,0,0,0\n";
  return d;
}

TEST(Rooms, OfficeRoomsEnteredFromTheTrajectory) {
  // Office rooms (tools/gen_worlds.py): room 0 is x 0.1-4.9, y 0.1-9.9; room 6 is
  // x 0.1-4.9, y 12.1-21.9; the corridor is y 10.1-11.9.
  const fs::path corridor = runDir("corridor", {{2.0, 11.0}, {10.0, 11.0}, {2.7, 10.0}});
  EXPECT_NE(output("python3 " + kRooms + " office " + corridor.string()).find("entered 0 of 12 rooms"),
            std::string::npos);
  // 0.2 m past the face is not inside; 0.5 m past it is.
  const fs::path edge = runDir("edge", {{2.7, 9.7}, {2.7, 12.3}});
  EXPECT_NE(output("python3 " + kRooms + " office " + edge.string()).find("entered 0 of 12 rooms"),
            std::string::npos);
  const fs::path two = runDir("two", {{2.7, 9.4}, {2.7, 9.3}, {3.0, 15.0}});
  const std::string o = output("python3 " + kRooms + " office " + two.string() + " " + corridor.string());
  EXPECT_NE(o.find("entered 2 of 12 rooms"), std::string::npos) << o;
  EXPECT_NE(o.find("union: entered 2 of 12 rooms"), std::string::npos) << o;
}

TEST(Rooms, CorridorWorldHasItsRoomsAndHalls) {
  const fs::path none = runDir("none", {{60.0, 28.5}});
  const std::string o = output("python3 " + kRooms + " corridor " + none.string());
  EXPECT_NE(o.find("entered 0 of 50 rooms"), std::string::npos) << o;  // 48 rooms and 2 halls
}

}  // namespace
