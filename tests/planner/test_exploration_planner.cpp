// ExplorationPlanner: goal utility, relocation, termination, stuck handling,
// hysteresis, blocked edges, determinism, and one case on a real LocalView.
#include "planner/exploration_planner.hpp"

#include "detector/local_view.hpp"
#include "detector/map.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

namespace explore {
namespace {

constexpr double kH = 0.75;  // sensor height: nodes sit this far above the ground contact

const EdgeCheck kFree = [](const Eigen::Vector3d&, const Eigen::Vector3d&) { return true; };

Rect everywhere() {
  Rect r;
  r.min = {-100, -100};
  r.max = {100, 100};
  return r;
}

Pose at(double x, double y, double yaw = 0.0) {
  Pose p;
  p.position = {x, y, 0.0};
  p.yaw = yaw;
  return p;
}

Eigen::Vector3d node(double x, double y) { return {x, y, kH}; }

// A window built by hand: nodes with parents, and frontiers as (node index, gain).
struct WindowBuilder {
  WindowResult w;
  int add(double x, double y, int parent) {
    w.nodes.push_back(node(x, y));
    w.parents.push_back(parent);
    w.gains.push_back(0.0);
    return static_cast<int>(w.nodes.size()) - 1;
  }
  // A straight chain of nodes 1 m apart from the node `from` to (x, y); returns the last.
  int chain(int from, double x, double y) {
    const Eigen::Vector3d a = w.nodes[static_cast<size_t>(from)];
    const int n = static_cast<int>(std::lround((node(x, y) - a).norm()));
    int last = from;
    for (int k = 1; k <= n; ++k) {
      const Eigen::Vector3d p = a + (node(x, y) - a) * (double(k) / n);
      last = add(p.x(), p.y(), last);
    }
    return last;
  }
  void frontier(int i, double gain) {
    w.gains[static_cast<size_t>(i)] = gain;
    Frontier f;
    f.position = w.nodes[static_cast<size_t>(i)];
    f.gain = gain;
    f.node = i;
    w.frontiers.push_back(f);
  }
};

ExplorationPlanner makePlanner(double weight = 0.25) {
  PlannerParams pp;
  pp.path_cost_weight = weight;
  return ExplorationPlanner(pp, FollowerParams{});
}

void update(ExplorationPlanner& p, const WindowResult& w, const Pose& robot, double t,
            const EdgeCheck& check = kFree) {
  p.update(w, check, everywhere(), kH, robot, t);
}

TEST(ExplorationPlanner, PicksTheHigherUtilityFrontier) {
  // Robot at the origin; a chain east. Frontier A at 2 m (gain 10), B at 10 m (gain 100).
  // w = 0.25: U_A = 10 e^-0.5 = 6.07 < U_B = 100 e^-2.5 = 8.21 -> B.
  // w = 0.50: U_A = 10 e^-1.0 = 3.68 > U_B = 100 e^-5.0 = 0.67 -> A.
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  const int a = b.chain(root, 2, 0);
  const int far = b.chain(a, 10, 0);
  b.frontier(far, 100.0);
  b.frontier(a, 10.0);
  for (double w : {0.25, 0.5}) {
    ExplorationPlanner p = makePlanner(w);
    update(p, b.w, at(0, 0), 0.0);
    ASSERT_TRUE(p.hasGoal());
    EXPECT_EQ(p.status(), PlannerStatus::Exploring);
    const Eigen::Vector3d expect = w < 0.4 ? node(10, 0) : node(2, 0);
    EXPECT_LT((p.goal() - expect).norm(), 1e-9) << "weight " << w;
    EXPECT_NEAR(p.stats().path_length, w < 0.4 ? 10.0 : 2.0, 1e-9);
    ASSERT_GE(p.path().size(), 2u);
    EXPECT_LT((p.path().front() - node(0, 0)).norm(), 1e-9);  // starts at the robot
    EXPECT_LT((p.path().back() - expect).norm(), 1e-9);
    EXPECT_FALSE(p.stats().relocating);
  }
}

TEST(ExplorationPlanner, RelocatesToARememberedFrontierWhenNoneIsLocal) {
  ExplorationPlanner p = makePlanner();
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  const int east = b.chain(root, 4, 0);
  const int west = b.chain(root, -8, 0);
  b.frontier(east, 50.0);  // U = 50 e^-1 = 18.4
  b.frontier(west, 20.0);  // U = 20 e^-2 = 2.7
  update(p, b.w, at(0, 0), 0.0);
  ASSERT_TRUE(p.hasGoal());
  EXPECT_LT((p.goal() - node(4, 0)).norm(), 1e-9);

  // The robot went east; the new window re-evaluates the east frontier: gain 0, and has none of its own.
  WindowBuilder b2;
  const int r2 = b2.add(4, 0, -1);
  b2.chain(r2, 6, 0);
  b2.chain(r2, 2, 0);
  update(p, b2.w, at(4, 0), 10.0);
  ASSERT_TRUE(p.hasGoal());
  EXPECT_TRUE(p.stats().relocating);
  EXPECT_EQ(p.stats().local_frontiers, 0);
  EXPECT_LT((p.goal() - node(-8, 0)).norm(), 1e-9);
  EXPECT_NEAR(p.stats().path_length, 12.0, 1e-9);
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);

  // At the west end nothing is left: complete.
  WindowBuilder b3;
  const int r3 = b3.add(-8, 0, -1);
  b3.chain(r3, -6, 0);
  update(p, b3.w, at(-8, 0), 30.0);
  EXPECT_FALSE(p.hasGoal());
  EXPECT_EQ(p.stats().frontiers_remembered, 0);
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);  // not before complete_time without frontiers
  update(p, b3.w, at(-8, 0), 30.0 + PlannerParams{}.complete_time);
  EXPECT_EQ(p.status(), PlannerStatus::Complete);
}

TEST(ExplorationPlanner, ClimbFirstGoesUpFirstThenLevelThenDown) {
  // A chain east on the floor (frontier at 4 m, gain 50: U = 18.4) and one west up a ramp
  // (rising 0.25 m per metre to 1 m above the floor at 4 m, gain 5: U = 1.8). With
  // climb_first 0.6 the tiers are by the robot's point (sensor height above its ground),
  // now or the highest of the run (climb_from).
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  const int east = b.chain(root, 4, 0);
  b.frontier(east, 50.0);
  int prev = root;
  for (int k = 1; k <= 4; ++k) {
    prev = b.add(-k, 0, prev);
    b.w.nodes[static_cast<size_t>(prev)].z() += 0.25 * k;
  }
  const int up = prev;
  b.frontier(up, 5.0);
  const Eigen::Vector3d up_pos = b.w.nodes[static_cast<size_t>(up)];
  {
    ExplorationPlanner p = makePlanner();  // off: utility alone
    update(p, b.w, at(0, 0), 0.0);
    ASSERT_TRUE(p.hasGoal());
    EXPECT_LT((p.goal() - node(4, 0)).norm(), 1e-9);
  }
  for (const std::string from : {"highest", "robot"}) {
    SCOPED_TRACE(from);
    PlannerParams pp;
    pp.climb_first = 0.6;
    pp.climb_from = from;
    ExplorationPlanner p(pp, FollowerParams{});
    update(p, b.w, at(0, 0), 0.0);
    ASSERT_TRUE(p.hasGoal());
    EXPECT_LT((p.goal() - up_pos).norm(), 1e-9);  // 1 m above the robot's point: first
    update(p, b.w, at(0, 0), 5.0);
    EXPECT_LT((p.goal() - up_pos).norm(), 1e-9);  // kept

    // Stood 0.8 m up the ramp (its frontier reached), a new frontier 1 m up (at -5.5 m,
    // gain 5: U = 2.8) is within 0.6 m of the robot's point: the level stood at, chosen
    // before the floor below (gain 50 at 7.2 m: U = 8.3), though it has less utility.
    Pose half = at(-3.2, 0);
    half.position.z() = 0.8;
    WindowBuilder b2;
    const int r2 = b2.add(-3.2, 0, -1);
    b2.w.nodes[0].z() += 0.8;
    const int e2 = b2.chain(r2, 0, 0);
    const int floor_end = b2.chain(e2, 4, 0);
    b2.frontier(floor_end, 50.0);
    const int up2 = b2.add(-5.5, 0, r2);
    b2.w.nodes[static_cast<size_t>(up2)].z() += 1.0;
    b2.frontier(up2, 5.0);
    update(p, b2.w, half, 10.0);
    ASSERT_TRUE(p.hasGoal());
    EXPECT_LT((p.goal() - b2.w.nodes[static_cast<size_t>(up2)]).norm(), 1e-9);
    // That one explored (gain 0), the floor's frontier is next.
    b2.w.frontiers.pop_back();
    b2.w.gains[static_cast<size_t>(up2)] = 0.0;
    update(p, b2.w, half, 15.0);
    ASSERT_TRUE(p.hasGoal());
    EXPECT_LT((p.goal() - node(4, 0)).norm(), 1e-9);

    // Back on the floor, a frontier 0.4 m up (gain 5 at 2 m: U = 3.0) and the floor's
    // (gain 50 at 4 m: U = 18.4, the goal). "robot": both are level with the robot, and
    // the goal stays. "highest": the level is still the one 0.8 m up, within 0.6 m of
    // the frontier 0.4 m up and not of the floor: that frontier comes first.
    WindowBuilder b3;
    const int r3 = b3.add(0, 0, -1);
    b3.frontier(b3.chain(r3, 4, 0), 50.0);
    const int low = b3.add(0, 2, r3);
    b3.w.nodes[static_cast<size_t>(low)].z() += 0.4;
    b3.frontier(low, 5.0);
    update(p, b3.w, at(0, 0), 20.0);
    ASSERT_TRUE(p.hasGoal());
    const Eigen::Vector3d expect = from == "robot" ? node(4, 0) : b3.w.nodes[static_cast<size_t>(low)];
    EXPECT_LT((p.goal() - expect).norm(), 1e-9);
  }
}

TEST(ExplorationPlanner, FreshRelocationGainsAreRecomputedBestFirst) {
  // Remembered frontiers west of the robot after it went east: A at -2 m (stored gain 50),
  // B at -8 m (30), C at -12 m (1). The map has since filled in at A (fresh gain 0);
  // B's is still 30. Stored: A is chosen. Fresh: A then B are recomputed and B is
  // chosen; C's stored utility cannot beat B's fresh one, so C is never recomputed.
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  const int east = b.chain(root, 4, 0);
  const int a = b.chain(root, -2, 0);
  const int bb = b.chain(a, -8, 0);
  const int c = b.chain(bb, -12, 0);
  b.frontier(east, 500.0);
  b.frontier(a, 50.0);
  b.frontier(bb, 30.0);
  b.frontier(c, 1.0);
  WindowBuilder there;
  there.chain(there.add(4, 0, -1), 6, 0);
  for (const std::string mode : {"stored", "fresh"}) {
    PlannerParams pp;
    pp.relocation_gain = mode;
    ExplorationPlanner p(pp, FollowerParams{});
    std::vector<double> asked;
    p.setFreshGain([&asked](const Eigen::Vector3d& q) {
      asked.push_back(q.x());
      return q.x() > -3 ? 0.0 : 30.0;
    });
    update(p, b.w, at(0, 0), 0.0);
    ASSERT_LT((p.goal() - node(4, 0)).norm(), 1e-9);
    EXPECT_TRUE(asked.empty());  // not for local frontiers
    update(p, there.w, at(4, 0), 10.0);
    ASSERT_TRUE(p.hasGoal());
    EXPECT_TRUE(p.stats().relocating);
    if (mode == "stored") {
      EXPECT_LT((p.goal() - node(-2, 0)).norm(), 1e-9);
      EXPECT_TRUE(asked.empty());
    } else {
      EXPECT_LT((p.goal() - node(-8, 0)).norm(), 1e-9);
      ASSERT_EQ(asked.size(), 2u);
      EXPECT_DOUBLE_EQ(asked[0], -2.0);
      EXPECT_DOUBLE_EQ(asked[1], -8.0);
      EXPECT_EQ(p.stats().fresh_gains, 2);
      EXPECT_EQ(p.rememberedGain(a), 0.0);  // stored: A is no frontier any more
    }
  }
}

TEST(ExplorationPlanner, BetweenWindowsAReachedGoalIsFollowedByNoneUnlessAsked) {
  for (bool between : {false, true}) {
    PlannerParams pp;
    pp.goal_between_windows = between;
    ExplorationPlanner p(pp, FollowerParams{});
    WindowBuilder b;
    const int root = b.add(0, 0, -1);
    const int east = b.chain(root, 4, 0);
    const int west = b.chain(root, -8, 0);
    b.frontier(east, 50.0);
    b.frontier(west, 20.0);
    update(p, b.w, at(0, 0), 0.0);
    ASSERT_TRUE(p.hasGoal());
    EXPECT_LT((p.goal() - node(4, 0)).norm(), 1e-9);
    // On the way (no window): the goal is kept either way.
    update(p, WindowResult{}, at(2, 0), 1.0);
    ASSERT_TRUE(p.hasGoal());
    EXPECT_LT((p.goal() - node(4, 0)).norm(), 1e-9);
    // Reached, still no window: a new goal only with goal_between_windows.
    update(p, WindowResult{}, at(4, 0), 2.0);
    EXPECT_EQ(p.hasGoal(), between) << between;
    if (between) {
      EXPECT_LT((p.goal() - node(-8, 0)).norm(), 1e-9);
    }
    EXPECT_EQ(p.status(), PlannerStatus::Exploring);
    // The next window chooses (here the remembered west frontier: none is local).
    WindowBuilder b2;
    const int r2 = b2.add(4, 0, -1);
    b2.chain(r2, 6, 0);
    update(p, b2.w, at(4, 0), 3.0);
    ASSERT_TRUE(p.hasGoal());
    EXPECT_LT((p.goal() - node(-8, 0)).norm(), 1e-9);
  }
}

TEST(ExplorationPlanner, CompleteWhenNoFrontierRemains) {
  ExplorationPlanner p = makePlanner();
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);
  WindowBuilder b;
  b.chain(b.add(0, 0, -1), 5, 0);
  update(p, b.w, at(0, 0), 0.0);
  EXPECT_FALSE(p.hasGoal());
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);
  update(p, b.w, at(0, 0), 4.5);
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);
  update(p, b.w, at(0, 0), 5.0);  // complete_time = 5 s without any frontier
  EXPECT_EQ(p.status(), PlannerStatus::Complete);
  EXPECT_NE(p.statusReason().find("nothing to explore from the start"), std::string::npos) << p.statusReason();
  const VelocityCommand c = p.command(at(0, 0), 0.1, 0.005);
  EXPECT_EQ(c.forward, 0.0);
  EXPECT_EQ(c.yaw_rate, 0.0);
}

TEST(ExplorationPlanner, EmptyWindowIsNotComplete) {
  ExplorationPlanner p = makePlanner();
  update(p, WindowResult{}, at(0, 0), 0.0);  // no nodes yet (e.g. nothing seen under the robot)
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);
  EXPECT_FALSE(p.hasGoal());
  update(p, WindowResult{}, at(0, 0), 100.0);
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);
  // A frontier appearing within complete_time keeps the run going.
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  update(p, b.w, at(0, 0), 101.0);  // only the root: no frontier yet
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);
  b.frontier(b.chain(root, 3, 0), 5.0);
  update(p, b.w, at(0, 0), 103.0);
  EXPECT_TRUE(p.hasGoal());
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);
}

TEST(ExplorationPlanner, AStuckRobotAbandonsAndBlacklistsItsGoal) {
  PlannerParams no_wedge;  // wedge recovery off: only the no-progress timer acts
  no_wedge.wedge_time = 1e9;
  no_wedge.retry_abandoned = 0;  // an abandoned goal stays abandoned (see the retry test below)
  ExplorationPlanner p(no_wedge, FollowerParams{});
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  const int east = b.chain(root, 10, 0);
  const int beside = b.add(10, 1.5, east);  // within blacklist_radius of the goal
  const int west = b.chain(root, -10, 0);
  b.frontier(east, 100.0);
  b.frontier(beside, 90.0);
  b.frontier(west, 1.0);
  update(p, b.w, at(0, 0), 0.0);
  ASSERT_TRUE(p.hasGoal());
  EXPECT_LT((p.goal() - node(10, 0)).norm(), 1e-9);
  const double stuck = PlannerParams{}.stuck_time;
  double gave_up = -1.0;
  for (int k = 0; k <= 5000; ++k) {  // 25 s at 200 Hz, never moving
    const double t = k * 0.005;
    p.command(at(0, 0), t, 0.005);
    if (!p.hasGoal()) {
      gave_up = t;
      break;
    }
  }
  EXPECT_NEAR(gave_up, stuck, 0.01);
  EXPECT_EQ(p.goalsAbandoned(), 1);
  ASSERT_EQ(p.blacklist().size(), 1u);
  EXPECT_LT((p.blacklist()[0] - node(10, 0)).norm(), 1e-9);
  // Next window (same tree): the frontier beside the abandoned goal is ignored too.
  update(p, b.w, at(0, 0), 25.0);
  ASSERT_TRUE(p.hasGoal());
  EXPECT_LT((p.goal() - node(-10, 0)).norm(), 1e-9);
  // Stuck again: nothing is left to try, the run ends.
  for (int k = 0; k <= 5000 && p.hasGoal(); ++k) p.command(at(0, 0), 25.0 + k * 0.005, 0.005);
  EXPECT_EQ(p.goalsAbandoned(), 2);
  // Every frontier is beside an abandoned goal but still reachable: not complete.
  // The robot never moved since t = 0: stuck once no_progress_time has passed.
  update(p, b.w, at(0, 0), 50.5);
  update(p, b.w, at(0, 0), 59.5);
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);
  update(p, b.w, at(0, 0), PlannerParams{}.no_progress_time);
  EXPECT_EQ(p.status(), PlannerStatus::Stuck);
  EXPECT_EQ(p.frontierCounts().left, 3);
  EXPECT_EQ(p.frontierCounts().reachable, 3);
  EXPECT_EQ(p.frontierCounts().abandoned, 3);
  EXPECT_NE(p.statusReason().find("no progress for 60 s"), std::string::npos) << p.statusReason();
  EXPECT_EQ(p.frontiersLeft().size(), 3u);
}

// retry_when_unreachable: the abandoned goal is tried again when the open frontiers
// left are all out of the roadmap's reach (here west, behind edges the view now refuses),
// not only when none is open. Off, the robot stands without a goal.
TEST(ExplorationPlanner, AbandonedGoalsAreRetriedWhenNothingOpenIsReachable) {
  const EdgeCheck wall = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return !(std::min(a.x(), b.x()) < -5.5 && std::max(a.x(), b.x()) > -5.5);  // a wall across x = -5.5
  };
  for (const bool on : {false, true}) {
    PlannerParams pp;
    pp.wedge_time = 1e9;
    pp.retry_when_unreachable = on;
    ExplorationPlanner p(pp, FollowerParams{});
    WindowBuilder b;
    const int root = b.add(0, 0, -1);
    b.frontier(b.chain(root, 10, 0), 100.0);
    b.frontier(b.chain(root, -10, 0), 1.0);
    update(p, b.w, at(0, 0), 0.0);  // seen open: every edge joins the roadmap
    ASSERT_TRUE(p.hasGoal()) << on;
    EXPECT_LT((p.goal() - node(10, 0)).norm(), 1e-9);
    for (int k = 0; k <= 5000 && p.hasGoal(); ++k) p.command(at(0, 0), k * 0.005, 0.005);
    EXPECT_EQ(p.blacklist().size(), 1u);  // east abandoned at 20 s
    update(p, b.w, at(0, 0), 20.5, wall);
    EXPECT_EQ(p.stats().frontiers_remembered, on ? 2 : 1) << on;  // west is open, not reachable
    EXPECT_EQ(p.stats().blacklist_lifts, on ? 1 : 0) << on;
    EXPECT_EQ(p.hasGoal(), on) << on;
    if (on) {
      EXPECT_LT((p.goal() - node(10, 0)).norm(), 1e-9);
    }
  }
}

// With only frontiers beside abandoned goals left, the goals are tried again, each
// place retry_abandoned times; a robot that still cannot get there ends stuck.
TEST(ExplorationPlanner, AbandonedGoalsAreRetriedWhenNothingElseIsLeft) {
  PlannerParams pp;
  pp.wedge_time = 1e9;
  pp.retry_abandoned = 1;
  ExplorationPlanner p(pp, FollowerParams{});
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  b.frontier(b.chain(root, 10, 0), 100.0);
  b.frontier(b.chain(root, -10, 0), 1.0);
  auto abandon = [&](double from) {  // never moving: the goal goes after stuck_time
    double t = from;
    for (int k = 0; k <= 5000 && p.hasGoal(); ++k) p.command(at(0, 0), t = from + k * 0.005, 0.005);
    return t;
  };
  update(p, b.w, at(0, 0), 0.0);
  ASSERT_TRUE(p.hasGoal());
  abandon(0.0);  // east abandoned at 20 s
  update(p, b.w, at(0, 0), 20.5);
  ASSERT_TRUE(p.hasGoal());
  EXPECT_LT((p.goal() - node(-10, 0)).norm(), 1e-9);
  abandon(20.5);  // west abandoned at 40.5 s: both blacklisted
  EXPECT_EQ(p.blacklist().size(), 2u);
  update(p, b.w, at(0, 0), 41.0);  // nothing open: both are lifted and east is chosen again
  EXPECT_EQ(p.stats().blacklist_lifts, 1);
  EXPECT_TRUE(p.blacklist().empty());
  ASSERT_TRUE(p.hasGoal());
  EXPECT_LT((p.goal() - node(10, 0)).norm(), 1e-9);
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);
  // The robot has not moved since t = 0: the honest end still comes at no_progress_time.
  update(p, b.w, at(0, 0), pp.no_progress_time);
  EXPECT_EQ(p.status(), PlannerStatus::Stuck);
  // A moved robot: after the retries, both places are abandoned for good.
  PlannerParams moving = pp;
  moving.no_progress_time = 1e9;
  ExplorationPlanner q(moving, FollowerParams{});
  update(q, b.w, at(0, 0), 0.0);
  double t = 0.0;
  for (int round = 0; round < 4; ++round) {
    for (int k = 0; k <= 5000 && q.hasGoal(); ++k) q.command(at(0, 0), t += 0.005, 0.005);
    update(q, b.w, at(0, 0), t += 0.5);
  }
  EXPECT_EQ(q.goalsAbandoned(), 4);  // east, west, then each once more
  EXPECT_FALSE(q.hasGoal());
  update(q, b.w, at(0, 0), t += 30.0);
  EXPECT_EQ(q.stats().blacklist_lifts, 0);
  EXPECT_FALSE(q.hasGoal());
  EXPECT_EQ(q.blacklist().size(), 2u);
}

TEST(ExplorationPlanner, AMovingRobotReachesItsGoal) {
  ExplorationPlanner p = makePlanner();
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  const int corner = b.chain(root, 6, 0);
  b.frontier(b.chain(corner, 6, 6), 50.0);
  update(p, b.w, at(0, 0), 0.0);
  ASSERT_TRUE(p.hasGoal());
  Pose r = at(0, 0);
  const double dt = 0.005;
  double t = 0.0;
  for (; t < 30.0 && p.hasGoal(); t += dt) {
    const VelocityCommand c = p.command(r, t, dt);
    r.position.x() += c.forward * std::cos(r.yaw) * dt;
    r.position.y() += c.forward * std::sin(r.yaw) * dt;
    r.yaw += c.yaw_rate * dt;
  }
  EXPECT_FALSE(p.hasGoal());
  EXPECT_LT(t, 12.0);
  EXPECT_EQ(p.goalsAbandoned(), 0);
  EXPECT_LT((r.position + Eigen::Vector3d(0, 0, kH) - node(6, 6)).norm(), PlannerParams{}.goal_reached + 0.05);
  // The reached frontier is not chosen again even if a later window still reports it.
  update(p, b.w, r, t);
  EXPECT_FALSE(p.hasGoal());
}

TEST(ExplorationPlanner, KeepsItsGoalUnlessAClearlyBetterOneAppears) {
  ExplorationPlanner p = makePlanner();
  auto window = [](double gain_b) {
    WindowBuilder b;
    const int root = b.add(0, 0, -1);
    b.frontier(b.chain(root, 5, 0), 100.0);  // A: U = 100 e^-1.25 = 28.7
    b.frontier(b.chain(root, 0, 5), gain_b);  // B: U = gain_b e^-1.25
    return b.w;
  };
  update(p, window(50.0), at(0, 0), 0.0);
  EXPECT_LT((p.goal() - node(5, 0)).norm(), 1e-9);
  update(p, window(120.0), at(0, 0), 0.5);  // better, but by less than switch_ratio 1.5
  EXPECT_LT((p.goal() - node(5, 0)).norm(), 1e-9);
  EXPECT_EQ(p.stats().goal_changes, 0);
  update(p, window(160.0), at(0, 0), 1.0);  // 1.6 x better: switch
  EXPECT_LT((p.goal() - node(0, 5)).norm(), 1e-9);
  EXPECT_EQ(p.stats().goal_changes, 1);
}

TEST(ExplorationPlanner, SkipsUnreachableFrontiers) {
  ExplorationPlanner p = makePlanner();
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  b.frontier(b.chain(root, 3, 0), 1.0);
  const int island = b.add(20, 0, -1);  // a second tree, never connected to the first
  b.frontier(b.chain(island, 22, 0), 1000.0);
  update(p, b.w, at(0, 0), 0.0);
  ASSERT_TRUE(p.hasGoal());
  EXPECT_LT((p.goal() - node(3, 0)).norm(), 1e-9);

  // Only the island's frontier left: no goal; after stuck_time of that, complete.
  ExplorationPlanner q = makePlanner();
  WindowBuilder c;
  c.chain(c.add(0, 0, -1), 3, 0);
  c.frontier(c.chain(c.add(20, 0, -1), 22, 0), 1000.0);
  update(q, c.w, at(0, 0), 0.0);
  EXPECT_FALSE(q.hasGoal());
  EXPECT_EQ(q.status(), PlannerStatus::Exploring);
  update(q, c.w, at(0, 0), 10.0);
  EXPECT_EQ(q.status(), PlannerStatus::Exploring);
  update(q, c.w, at(0, 0), 20.0);
  EXPECT_EQ(q.status(), PlannerStatus::Complete);
  EXPECT_EQ(q.frontierCounts().left, 1);
  EXPECT_EQ(q.frontierCounts().reachable, 0);
  EXPECT_NE(q.statusReason().find("nothing to explore from the start"), std::string::npos) << q.statusReason();
}

TEST(ExplorationPlanner, StuckWhenTheRobotMakesNoProgressWithFrontiersLeft) {
  // A goal 10 m east that the robot never gets closer to (held against a wall).
  WindowBuilder b;
  b.frontier(b.chain(b.add(0, 0, -1), 10, 0), 10.0);
  ExplorationPlanner p = makePlanner();
  const double limit = PlannerParams{}.no_progress_time;
  for (double t = 0.0; t < limit; t += 0.5) {
    update(p, b.w, at(0, 0), t);
    ASSERT_EQ(p.status(), PlannerStatus::Exploring) << "t = " << t;
  }
  update(p, b.w, at(0.5, 0), limit);  // 0.5 m is less than progress_distance
  EXPECT_EQ(p.status(), PlannerStatus::Stuck);
  EXPECT_EQ(p.frontierCounts().reachable, 1);
  EXPECT_NE(p.statusReason().find("no progress"), std::string::npos) << p.statusReason();

  // Moving 1 m every 30 s is progress: never stuck.
  ExplorationPlanner q = makePlanner();
  for (double t = 0.0; t <= 3 * limit; t += 0.5) {
    update(q, b.w, at(std::floor(t / 30.0) * 1.0, 0), t);
    ASSERT_EQ(q.status(), PlannerStatus::Exploring) << "t = " << t;
  }
}

TEST(ExplorationPlanner, ARobotThatNeverMovedIsNotComplete) {
  // A frontier 3 m away at the start; later windows find nothing there any more,
  // but the robot has not moved: not complete (its frontiers went without it).
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  b.frontier(b.chain(root, 3, 0), 10.0);
  WindowBuilder none;
  none.chain(none.add(0, 0, -1), 3, 0);
  ExplorationPlanner p = makePlanner();
  update(p, b.w, at(0, 0), 0.0);
  ASSERT_TRUE(p.hasGoal());
  for (double t = 0.5; t < 60.0; t += 0.5) {
    update(p, none.w, at(0, 0), t);
    ASSERT_EQ(p.status(), PlannerStatus::Exploring) << "t = " << t;
  }
  update(p, none.w, at(0, 0), 60.0);
  EXPECT_EQ(p.status(), PlannerStatus::Stuck);
  EXPECT_NE(p.statusReason().find("never moved"), std::string::npos) << p.statusReason();
  EXPECT_EQ(p.frontierCounts().left, 0);

  // The same after driving 3 m: complete after complete_time, "no frontier left".
  ExplorationPlanner q = makePlanner();
  update(q, b.w, at(0, 0), 0.0);
  WindowBuilder there;
  there.chain(there.add(3, 0, -1), 0, 0);
  update(q, there.w, at(3, 0), 10.0);
  EXPECT_EQ(q.status(), PlannerStatus::Exploring);
  update(q, there.w, at(3, 0), 10.0 + PlannerParams{}.complete_time);
  EXPECT_EQ(q.status(), PlannerStatus::Complete);
  EXPECT_EQ(q.statusReason(), "no frontier left");
}

// A planner whose first window (robot at the origin) had a frontier 4 m east: the
// robot then drives there (the tests below place it at (4, 0)).
ExplorationPlanner goingFourMetresEast() {
  WindowBuilder b;
  b.frontier(b.chain(b.add(0, 0, -1), 4, 0), 10.0);
  ExplorationPlanner p = makePlanner();
  update(p, b.w, at(0, 0), 0.0);
  return p;
}

TEST(ExplorationPlanner, BoxedInWithFrontiersLeftIsStuckNotComplete) {
  // As below (it drove 4 m, a frontier is left on an island it cannot reach), but the
  // view refuses every edge out of the robot's spot (pressed against a wall: its tree
  // is the root alone): stuck after stuck_time, not complete.
  ExplorationPlanner p = goingFourMetresEast();
  const EdgeCheck boxed = [](const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
    return (a - node(4, 0)).head<2>().norm() > 0.1 && (c - node(4, 0)).head<2>().norm() > 0.1;
  };
  WindowBuilder c;
  c.add(4, 0, -1);
  c.frontier(c.chain(c.add(20, 0, -1), 22, 0), 50.0);
  update(p, c.w, at(4, 0), 10.0, boxed);
  EXPECT_FALSE(p.hasGoal());
  update(p, c.w, at(4, 0), 10.0 + PlannerParams{}.stuck_time - 0.5, boxed);
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);
  update(p, c.w, at(4, 0), 10.0 + PlannerParams{}.stuck_time, boxed);
  EXPECT_EQ(p.status(), PlannerStatus::Stuck);
  EXPECT_FALSE(p.frontierCounts().checked_start);
  EXPECT_NE(p.statusReason().find("boxed in"), std::string::npos) << p.statusReason();
}

TEST(ExplorationPlanner, UnreachableFrontiersLeftAfterMovingEndComplete) {
  // Explored its own part (it drove 4 m); a frontier remains on a roadmap island
  // it cannot reach: complete after stuck_time, and the reason says what is left.
  ExplorationPlanner p = goingFourMetresEast();
  WindowBuilder c;
  c.chain(c.add(4, 0, -1), 0, 0);
  c.frontier(c.chain(c.add(20, 0, -1), 22, 0), 50.0);
  update(p, c.w, at(4, 0), 10.0);
  EXPECT_FALSE(p.hasGoal());
  update(p, c.w, at(4, 0), 10.0 + PlannerParams{}.stuck_time - 0.5);
  EXPECT_EQ(p.status(), PlannerStatus::Exploring);
  update(p, c.w, at(4, 0), 10.0 + PlannerParams{}.stuck_time);
  EXPECT_EQ(p.status(), PlannerStatus::Complete);
  EXPECT_NE(p.statusReason().find("no reachable frontier left: 1 frontier node(s) left, 0 reachable"),
            std::string::npos)
      << p.statusReason();
}

TEST(ExplorationPlanner, FrontiersBeyondARefusedEdgeEndStuckNotComplete) {
  // As above (it drove 4 m), but two frontiers are on the roadmap, 3-4 m further east,
  // behind an edge the view refuses when the path is checked (a door the tree passed
  // and the body check, with what the robot saw since, does not): the planner removes
  // that edge, nothing is reachable, and the run is stuck ("blocked"), not complete.
  ExplorationPlanner p = goingFourMetresEast();
  WindowBuilder c;
  const int seven = c.chain(c.add(4, 0, -1), 7, 0);
  c.frontier(seven, 40.0);
  c.frontier(c.chain(seven, 8, 0), 50.0);
  update(p, c.w, at(4, 0), 10.0);
  ASSERT_TRUE(p.hasGoal());
  const EdgeCheck door = [](const Eigen::Vector3d& a, const Eigen::Vector3d& q) {
    return (a - q).norm() < 1e-9 || std::max(a.x(), q.x()) < 6.5 || std::min(a.x(), q.x()) > 6.5;
  };
  double t = 10.5;
  for (; t < 200.0 && p.status() == PlannerStatus::Exploring; t += 0.5) update(p, WindowResult{}, at(4, 0), t, door);
  EXPECT_EQ(p.status(), PlannerStatus::Stuck) << p.statusReason();
  EXPECT_NE(p.statusReason().find("blocked: 2 frontier node(s) lie beyond roadmap edges the view's check refused"),
            std::string::npos)
      << p.statusReason();
  EXPECT_EQ(p.frontierCounts().reachable, 0);
  EXPECT_EQ(p.frontierCounts().behind_refused, 2);
  // With the edge passing, the same planner keeps its goal beyond it all that time.
  ExplorationPlanner q = goingFourMetresEast();
  update(q, c.w, at(4, 0), 10.0);
  for (double u = 10.5; u < t; u += 0.5) update(q, WindowResult{}, at(4, 0), u);
  EXPECT_EQ(q.status(), PlannerStatus::Exploring) << q.statusReason();
  EXPECT_TRUE(q.hasGoal());
}

TEST(ExplorationPlanner, StrandedOffTheRoadmapWithFrontiersLeftIsStuckNotComplete) {
  // It drove 4 m east to a frontier; two are left west of its start. There the view
  // refuses everything west of x = 3.5 (its tree reaches only 1 m east): each path
  // west loses its first edge, and with it the roadmap back to the start. What the robot
  // cannot reach now says nothing about the world (the garage run this comes from stood
  // still with 1614 frontier nodes left): not complete, but stuck once
  // no_progress_time has passed.
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  b.frontier(b.chain(root, 4, 0), 50.0);
  const int west = b.chain(root, -3, 0);
  b.frontier(west, 20.0);
  b.frontier(b.chain(west, -5, 0), 20.0);
  ExplorationPlanner p = makePlanner();
  update(p, b.w, at(0, 0), 0.0);
  ASSERT_LT((p.goal() - node(4, 0)).norm(), 1e-9);
  const EdgeCheck east_only = [](const Eigen::Vector3d& a, const Eigen::Vector3d& q) {
    return (a - q).norm() < 1e-9 || (a.x() > 3.5 && q.x() > 3.5);
  };
  WindowBuilder c;
  c.chain(c.add(4, 0, -1), 5, 0);
  const double limit = PlannerParams{}.no_progress_time;
  for (double t = 10.0; t < 10.0 + limit; t += 0.5) {
    update(p, c.w, at(4, 0), t, east_only);
    ASSERT_EQ(p.status(), PlannerStatus::Exploring) << "t = " << t << ": " << p.statusReason();
  }
  const FrontierCounts& k = p.frontierCounts();
  EXPECT_EQ(k.left, 2);
  EXPECT_EQ(k.reachable, 0);
  EXPECT_FALSE(k.start_reachable);
  EXPECT_TRUE(k.checked_start);  // not boxed in: it may drive east
  update(p, c.w, at(4, 0), 10.0 + limit, east_only);
  EXPECT_EQ(p.status(), PlannerStatus::Stuck);
  EXPECT_NE(p.statusReason().find("stranded"), std::string::npos) << p.statusReason();
}

TEST(ExplorationPlanner, FrontiersBeyondTheCheckRangeAreNotDroppedByTheView) {
  // Frontiers at 5 m and 20 m east; the view refuses both spots (its turning-circle
  // check). Within frontier_check_range (15 m) the near one is dropped; the far one is
  // kept until the robot comes within the range. With range 0 both are dropped at once.
  WindowBuilder b;
  const int near = b.chain(b.add(0, 0, -1), 5, 0);
  const int far = b.chain(near, 20, 0);
  b.frontier(near, 10.0);
  b.frontier(far, 50.0);
  const EdgeCheck refuse = [](const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
    if ((a - c).norm() > 1e-9) return true;
    return (a - node(5, 0)).norm() > 1e-6 && (a - node(20, 0)).norm() > 1e-6;
  };
  for (const double range : {15.0, 0.0}) {
    PlannerParams pp;
    pp.frontier_check_range = range;
    ExplorationPlanner p(pp, FollowerParams{});
    update(p, b.w, at(0, 0), 0.0, refuse);
    EXPECT_EQ(p.stats().frontiers_dropped, range > 0 ? 1 : 2) << range;
    ASSERT_EQ(p.frontiersLeft().size(), range > 0 ? 1u : 0u) << range;
    if (range == 0) continue;
    EXPECT_LT((p.frontiersLeft()[0] - node(20, 0)).norm(), 1e-9);
    EXPECT_TRUE(p.hasGoal());
    // The robot drove to 10 m: the far frontier is 10 m away now, and judged.
    update(p, WindowResult{}, at(10, 0), 5.0, refuse);
    EXPECT_EQ(p.stats().frontiers_dropped, 1);
    EXPECT_TRUE(p.frontiersLeft().empty());
  }
}

TEST(ExplorationPlanner, BodyFrontierCheckKeepsANodeTheRobotCanDriveOnto) {
  // Frontiers at (5, 0), reached along x, and (0, 5), reached along y. The view refuses
  // the turning circle at both, and the body at either only when it heads along y.
  // "turn" drops both; "body" keeps the one the robot can drive onto along its edge.
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  b.frontier(b.chain(root, 5, 0), 10.0);
  b.frontier(b.chain(root, 0, 5), 10.0);
  const EdgeCheck check = [](const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
    const double len = (a - c).norm();
    if (len < 1e-9) return (a - node(5, 0)).norm() > 1e-6 && (a - node(0, 5)).norm() > 1e-6;
    if (len < 0.1) return std::abs(a.y() - c.y()) < 1e-9;  // the body at the node: along x only
    return true;
  };
  for (const std::string rule : {"turn", "body"}) {
    PlannerParams pp;
    pp.frontier_check = rule;
    ExplorationPlanner p(pp, FollowerParams{});
    update(p, b.w, at(0, 0), 0.0, check);
    EXPECT_EQ(p.stats().frontiers_dropped, rule == "turn" ? 2 : 1) << rule;
    ASSERT_EQ(p.frontiersLeft().size(), rule == "turn" ? 0u : 1u) << rule;
    if (rule == "body") {
      EXPECT_LT((p.frontiersLeft()[0] - node(5, 0)).norm(), 1e-9);
    }
  }
}

TEST(ExplorationPlanner, ATurnInPlaceNeedsTheTurningCircle) {
  // The only route turns 90 deg at (3, 0): the follower turns on the spot there. The
  // check accepts the body along axis-parallel edges (no corner cutting); a zero-length
  // check (the turning circle) fails at (3, 0) when `tight`.
  WindowBuilder b;
  const int corner = b.chain(b.add(0, 0, -1), 3, 0);
  b.frontier(b.chain(corner, 3, 3), 10.0);
  for (const bool tight : {false, true}) {
    const EdgeCheck check = [tight](const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
      if ((a - c).norm() < 1e-9) return !(tight && (a - node(3, 0)).norm() < 1e-6);
      return std::abs(a.x() - c.x()) < 1e-9 || std::abs(a.y() - c.y()) < 1e-9;
    };
    ExplorationPlanner p = makePlanner();
    update(p, b.w, at(0, 0), 0.0, check);
    EXPECT_EQ(p.hasGoal(), !tight) << tight;
    // Tight: the edge out of the turn goes, then the 2 m one (3,0)-(3,2) the roadmap added.
    EXPECT_EQ(p.stats().edges_removed, tight ? 2 : 0) << tight;
  }
}

// A 1.8 m corridor along x (wall faces at y = +-0.9) with an 0.8 m door in its lower wall
// (x 4.6..5.4, the wall 0.2 m thick) into a room below; the check sweeps the 0.6 m body
// along edges and needs 0.52 m (the turning circle 0.42 + 0.1) for a turn in place.
struct CorridorWithDoor {
  std::vector<std::array<double, 4>> walls{{-10, 0.9, 20, 1.1}, {-10, -1.1, 4.6, -0.9}, {5.4, -1.1, 20, -0.9}};
  double clearance(const Eigen::Vector2d& p) const {
    double best = 1e9;
    for (const auto& w : walls) {
      const double dx = std::max({w[0] - p.x(), 0.0, p.x() - w[2]}), dy = std::max({w[1] - p.y(), 0.0, p.y() - w[3]});
      best = std::min(best, std::hypot(dx, dy));
    }
    return best;
  }
  bool check(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    const Eigen::Vector2d d = (b - a).head<2>();
    const double len = d.norm();
    if (len < 1e-9) return clearance(a.head<2>()) >= 0.52;
    const Eigen::Vector2d u = d / len, v(-u.y(), u.x()), c = 0.5 * (a + b).head<2>();
    const double hl = 0.5 * len + 0.3, hw = 0.3;
    for (const auto& w : walls) {  // separating axes of the swept body and the wall
      const Eigen::Vector2d wc(0.5 * (w[0] + w[2]), 0.5 * (w[1] + w[3])), wh(0.5 * (w[2] - w[0]), 0.5 * (w[3] - w[1]));
      const Eigen::Vector2d e = wc - c;
      const bool apart = std::abs(e.x()) >= wh.x() + std::abs(u.x()) * hl + std::abs(v.x()) * hw ||
                         std::abs(e.y()) >= wh.y() + std::abs(u.y()) * hl + std::abs(v.y()) * hw ||
                         std::abs(e.dot(u)) >= hl + wh.x() * std::abs(u.x()) + wh.y() * std::abs(u.y()) ||
                         std::abs(e.dot(v)) >= hw + wh.x() * std::abs(v.x()) + wh.y() * std::abs(v.y());
      if (!apart) return false;
    }
    return true;
  }
};

ExplorationPlanner centringPlanner(double shift, const CorridorWithDoor& world) {
  PlannerParams pp;
  pp.centre_shift = shift;
  ExplorationPlanner p(pp, FollowerParams{});
  p.setClearance([&world](const Eigen::Vector2d& q) { return world.clearance(q); });
  return p;
}

TEST(ExplorationPlanner, CentringMovesATurnOffTheWallAndRunsThroughTheDoorsMiddle) {
  // The tree runs 0.4 m from the upper wall, turns down at x = 5.07 (0.07 m off the
  // door's middle) and goes into the room: the turn there leaves 0.4 m, not 0.52. With
  // centring the path turns where the circle fits and passes the door in its middle.
  const CorridorWithDoor world;
  const EdgeCheck check = [&world](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return world.check(a, b); };
  WindowBuilder b;
  const int turn = b.chain(b.add(0, 0.5, -1), 5.07, 0.5);
  b.frontier(b.chain(turn, 5.07, -2.0), 10.0);
  {  // Without centring the edge out of the turn goes and the room is out of reach.
    ExplorationPlanner p = centringPlanner(0.0, world);
    p.update(b.w, check, everywhere(), kH, at(0, 0.5), 0.0);
    EXPECT_FALSE(p.hasGoal());
  }
  ExplorationPlanner p = centringPlanner(0.4, world);
  p.update(b.w, check, everywhere(), kH, at(0, 0.5), 0.0);
  ASSERT_TRUE(p.hasGoal());
  const std::vector<Eigen::Vector3d>& path = p.path();
  ASSERT_GE(path.size(), 3u);
  bool middle = false;
  for (std::size_t k = 1; k + 1 < path.size(); ++k) {
    const Eigen::Vector2d in = (path[k] - path[k - 1]).head<2>(), out = (path[k + 1] - path[k]).head<2>();
    if (in.normalized().dot(out.normalized()) < 0.5) {  // turned in place here: the circle fits
      EXPECT_GE(world.clearance(path[k].head<2>()), 0.52) << k;
    }
    // A waypoint in the door's middle (or its run-up or run-out).
    middle |= std::abs(path[k].x() - 5.0) < 0.011 && path[k].y() > -1.6 && path[k].y() < -0.4;
  }
  EXPECT_TRUE(middle);
  for (std::size_t k = 0; k + 1 < path.size(); ++k) EXPECT_TRUE(world.check(path[k], path[k + 1])) << k;
}

TEST(ExplorationPlanner, CentringTurnsWhereTheCircleFitsWhenTheRobotCannotTurnWhereItIs) {
  // The robot stopped 0.4 m from the upper wall heading west; its goal lies east: it
  // first drives on a little (within 50 deg of its heading) to where it can turn.
  const CorridorWithDoor world;
  const EdgeCheck check = [&world](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return world.check(a, b); };
  WindowBuilder b;
  b.frontier(b.chain(b.add(2, 0.0, -1), 8, 0.0), 10.0);
  ExplorationPlanner p = centringPlanner(0.4, world);
  p.update(b.w, check, everywhere(), kH, at(2.0, 0.5, M_PI), 0.0);
  ASSERT_TRUE(p.hasGoal());
  const std::vector<Eigen::Vector3d>& path = p.path();
  ASSERT_GE(path.size(), 3u);
  const Eigen::Vector2d q = path[1].head<2>();
  EXPECT_LT(q.x(), 2.0);
  EXPECT_GE(world.clearance(q), 0.65 - 1e-9);
  EXPECT_GT((q - Eigen::Vector2d(2.0, 0.5)).normalized().dot(Eigen::Vector2d(-1, 0)), std::cos(50 * M_PI / 180));
}

TEST(ExplorationPlanner, DoorRunsReplaceARefusedDiagonalEdgeThroughADoor) {
  // The tree crossed the door diagonally (from (4, 0) to a frontier at (5.6, -2)) when the
  // view was lenient; the view now refuses those edges. With door_runs the path runs
  // through the door's middle along its axis; without, the room is out of reach.
  const CorridorWithDoor world;
  const EdgeCheck check = [&world](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return world.check(a, b); };
  WindowBuilder b;
  b.frontier(b.chain(b.chain(b.add(0, 0, -1), 4, 0), 5.6, -2.0), 10.0);
  for (const bool runs : {false, true}) {
    PlannerParams pp;
    pp.centre_shift = 0.4;
    pp.door_runs = runs;
    ExplorationPlanner p(pp, FollowerParams{});
    p.setClearance([&world](const Eigen::Vector2d& q) { return world.clearance(q); });
    p.update(b.w, kFree, everywhere(), kH, at(0, 0), 0.0);
    ASSERT_TRUE(p.hasGoal());
    p.update(WindowResult{}, check, everywhere(), kH, at(0, 0), 0.5);
    EXPECT_EQ(p.hasGoal(), runs);
    if (!runs) continue;
    EXPECT_GE(p.stats().door_runs, 1);
    const std::vector<Eigen::Vector3d>& path = p.path();
    for (std::size_t k = 0; k + 1 < path.size(); ++k) EXPECT_TRUE(world.check(path[k], path[k + 1])) << k;
    bool before = false, after = false;  // the run's two ends, on the door's axis (x = 5)
    for (const Eigen::Vector3d& q : path) {
      before |= std::abs(q.x() - 5.0) < 0.02 && q.y() > -0.9 && q.y() < -0.3;
      after |= std::abs(q.x() - 5.0) < 0.02 && q.y() < -1.1 && q.y() > -1.7;
    }
    EXPECT_TRUE(before);
    EXPECT_TRUE(after);
  }
}

TEST(ExplorationPlanner, RemovesBlockedEdgesAndReplans) {
  // Two routes east to a frontier at (6,0): straight along y = 0, or a detour via y = 3.
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  const int goal = b.chain(root, 6, 0);
  const int up = b.chain(root, 0, 3);
  const int over = b.chain(up, 6, 3);
  b.chain(over, 6, 1);  // ends 1 m from the goal node: connected to it
  b.frontier(goal, 100.0);
  ExplorationPlanner p = makePlanner();
  update(p, b.w, at(0, 0), 0.0);
  ASSERT_TRUE(p.hasGoal());
  EXPECT_NEAR(p.stats().path_length, 6.0, 1e-9);
  // An obstacle appears at (3, 0): edges passing within 0.5 m of it are refused.
  const EdgeCheck blocked = [](const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
    const Eigen::Vector2d o(3, 0), p0 = a.head<2>(), ab = c.head<2>() - p0;
    const double t = std::clamp((o - p0).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
    return (p0 + t * ab - o).norm() > 0.5;
  };
  update(p, b.w, at(0, 0), 0.5, blocked);
  ASSERT_TRUE(p.hasGoal());
  EXPECT_GE(p.stats().edges_removed, 1);
  // Up, over and down (12 m; diagonal connections cut the two corners: 8 + 2 sqrt(2)).
  EXPECT_NEAR(p.stats().path_length, 8.0 + 2.0 * std::sqrt(2.0), 1e-9);
  for (size_t k = 0; k + 1 < p.path().size(); ++k) EXPECT_TRUE(blocked(p.path()[k], p.path()[k + 1]));
}

TEST(ExplorationPlanner, SameInputsGiveTheSameResult) {
  auto run = []() {
    ExplorationPlanner p = makePlanner();
    std::vector<Eigen::Vector3d> trace;
    for (int k = 0; k < 5; ++k) {
      WindowBuilder b;
      const int root = b.add(k, 0, -1);
      b.frontier(b.chain(root, k + 5, 2), 10.0 + k);
      b.frontier(b.chain(root, k - 3, -4), 30.0 - k);
      update(p, b.w, at(k, 0), 0.5 * k);
      trace.insert(trace.end(), p.path().begin(), p.path().end());
    }
    return std::make_pair(trace, p.roadmapEdges());
  };
  EXPECT_EQ(run(), run());
}

TEST(ExplorationPlanner, RoadmapStaysOffAWallInARealLocalView) {
  // A floor at z = 0 over [-6, 6]^2 (free above) and a wall x in [3, 3.3], y in [-6, 1].
  MapParams mp;
  mp.resolution = 0.3;
  OccupancyMap map(mp);
  octomap::OcTree& tree = map.tree();
  const double res = mp.resolution;
  auto wall = [](double x, double y) { return x >= 3.0 && x < 3.3 && y < 1.0; };
  for (double x = -6 + res / 2; x < 6; x += res)
    for (double y = -6 + res / 2; y < 6; y += res) {
      tree.updateNode(octomap::point3d(float(x), float(y), float(-res / 2)), 3.0f);
      for (double z = res / 2; z < 2.4; z += res)
        tree.updateNode(octomap::point3d(float(x), float(y), float(z)), wall(x, y) ? 3.0f : -3.0f);
    }
  LocalView view{TerrainParams{}};
  Rect area;
  area.min = {-6, -6};
  area.max = {6, 6};
  view.build(map, area, 0.0);
  ASSERT_TRUE(view.nodeValid(node(2, 0)));
  ASSERT_TRUE(view.nodeValid(node(4, 0)));
  ASSERT_FALSE(view.edgeTraversable(node(2, 0), node(4, 0)));

  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  const int west = b.chain(root, 2, 0);
  const int n1 = b.chain(root, 0, 2);
  const int n2 = b.chain(n1, 4, 2);
  const int east = b.chain(n2, 4, 0);
  b.frontier(east, 20.0);
  (void)west;
  ExplorationPlanner p = makePlanner();
  p.update(b.w, view, at(0, 0), 0.0);
  ASSERT_TRUE(p.hasGoal());
  for (const auto& e : p.roadmapEdges())
    EXPECT_TRUE(view.edgeTraversable(p.roadmapNodes()[size_t(e.first)], p.roadmapNodes()[size_t(e.second)]))
        << e.first << "-" << e.second;
  EXPECT_GT(p.stats().path_length, 4.0 + 2.0);  // around the wall's end, not through it
  for (size_t k = 0; k + 1 < p.path().size(); ++k)
    EXPECT_TRUE(view.edgeTraversable(p.path()[k], p.path()[k + 1]));
}

}  // namespace
}  // namespace explore

namespace explore {
namespace {

TEST(ExplorationPlannerRecovery, AWedgedVehicleBacksOff) {
  ExplorationPlanner p = makePlanner();
  WindowBuilder b;
  b.frontier(b.chain(b.add(0, 0, -1), 10, 0), 100.0);
  update(p, b.w, at(0, 0), 0.0);
  ASSERT_TRUE(p.hasGoal());
  const PlannerParams pp;
  double first_reverse = -1.0, last_reverse = -1.0;
  for (int k = 0; k <= 800; ++k) {  // 4 s at 200 Hz, the vehicle pinned in place
    const double t = k * 0.005;
    const VelocityCommand c = p.command(at(0, 0), t, 0.005);
    if (c.forward < 0.0) {
      EXPECT_DOUBLE_EQ(c.forward, -pp.recovery_speed);
      EXPECT_DOUBLE_EQ(c.yaw_rate, 0.0);
      if (first_reverse < 0) first_reverse = t;
      last_reverse = t;
    }
  }
  EXPECT_NEAR(first_reverse, pp.wedge_time, 0.01);
  EXPECT_NEAR(last_reverse - first_reverse, pp.recovery_time, 0.01);
  EXPECT_EQ(p.recoveries(), 1);
  EXPECT_TRUE(p.hasGoal());  // backing off once is not giving up
  // Pinned again after backing off: the second wedge abandons the goal.
  double gave_up = -1.0;
  for (int k = 801; k <= 1600 && gave_up < 0; ++k)
    if (p.command(at(0, 0), k * 0.005, 0.005), !p.hasGoal()) gave_up = k * 0.005;
  EXPECT_NEAR(gave_up, 2 * pp.wedge_time + pp.recovery_time, 0.01);
  EXPECT_EQ(p.recoveries(), 2);
  EXPECT_EQ(p.goalsAbandoned(), 1);
}

TEST(ExplorationPlannerRecovery, ARecoveryThatGotNowhereMakesTheNextGoTheOtherWay) {
  // recovery_flip: pinned through the first recovery (the reverse held), the second drives
  // forward; one that moved the robot keeps its direction. Off, every recovery reverses.
  for (const bool flip : {false, true}) {
    PlannerParams pp;
    pp.recovery_flip = flip;
    pp.wedge_abandon = 0;  // keep the goal through every wedge
    ExplorationPlanner p(pp, FollowerParams{});
    WindowBuilder b;
    b.frontier(b.chain(b.add(0, 0, -1), 10, 0), 100.0);
    update(p, b.w, at(0, 0), 0.0);
    ASSERT_TRUE(p.hasGoal());
    std::vector<double> dirs;  // the sign of each recovery's first command
    double x = 0.0, last = 0.0;
    for (int k = 0; k <= 3200; ++k) {  // 16 s at 200 Hz
      const double t = k * 0.005;
      const long before = p.recoveries();
      const VelocityCommand c = p.command(at(x, 0), t, 0.005);
      if (p.recoveries() > before) dirs.push_back(c.forward > 0.0 ? 1.0 : -1.0);
      // Held through the first two recoveries; from the third on the robot moves as told.
      if (p.recoveries() >= 3 && t < last + 1.0) x += c.forward * 0.005;
      if (p.recoveries() > before) last = t;
    }
    ASSERT_GE(dirs.size(), 4u) << flip;
    if (!flip) {
      for (const double d : dirs) EXPECT_EQ(d, -1.0);
      continue;
    }
    EXPECT_EQ(dirs[0], -1.0);  // first: reverse, as always
    EXPECT_EQ(dirs[1], 1.0);   // the reverse got nowhere: forward
    EXPECT_EQ(dirs[2], -1.0);  // nor did that: back again
    EXPECT_EQ(dirs[3], -1.0);  // the third moved the robot: the same way again
  }
}

TEST(ExplorationPlannerRecovery, EdgesAWedgeRemovedAreRestoredWhenNothingIsReachable) {
  // A chain from (-4, 0) east to a frontier at (10, 0), a branch from (5, 0) to another
  // at (5, 3). Pinned at (0, 0) heading east, the robot backs off twice (the second
  // wedge abandons the goal) and the edges ahead go; from (-4, 0) the other frontier is
  // cut off. Once nothing is reachable they come back (once per stuck_time) with the
  // view's refusals, and the robot has a goal again.
  ExplorationPlanner p = makePlanner();
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  b.chain(root, -4, 0);
  const int mid = b.chain(root, 5, 0);
  b.frontier(b.chain(mid, 10, 0), 100.0);
  b.frontier(b.chain(mid, 5, 3), 10.0);
  update(p, b.w, at(0, 0), 0.0);
  ASSERT_TRUE(p.hasGoal());
  ASSERT_LT((p.goal() - node(10, 0)).norm(), 1e-9);
  const size_t edges = p.roadmapEdges().size();
  const PlannerParams pp;
  double t = 0.0;
  for (; p.goalsAbandoned() == 0; t += 0.005) p.command(at(0, 0), t, 0.005);
  EXPECT_EQ(p.recoveries(), 2);
  EXPECT_LT(p.roadmapEdges().size(), edges);
  WindowResult only_root;  // backed off to (-4, 0), where the detector grows nothing
  only_root.nodes = {node(-4, 0)};
  only_root.parents = {-1};
  only_root.gains = {0.0};
  bool restored = false;
  for (double u = t + 0.5; u < t + pp.stuck_time + 1.0 && !restored; u += 0.5) {
    update(p, only_root, at(-4, 0), u);
    restored = p.roadmapEdges().size() == edges;
  }
  EXPECT_TRUE(restored);
  EXPECT_GE(p.stats().edges_restored, 1);
  EXPECT_TRUE(p.hasGoal());
  EXPECT_LT((p.goal() - node(5, 3)).norm(), 1e-9);
}

TEST(ExplorationPlannerRecovery, NoRecoveryWhileMovingOrIdle) {
  ExplorationPlanner p = makePlanner();
  for (int k = 0; k <= 1000; ++k) EXPECT_EQ(p.command(at(0, 0), k * 0.005, 0.005).forward, 0.0);  // no goal
  EXPECT_EQ(p.recoveries(), 0);
}

TEST(ExplorationPlannerRecovery, StartsFromConnectedNodesWhenTheViewRefusesTheRobotsSpot) {
  // Every edge coming within 0.3 m of the robot's spot (2, 0.3) is refused, as
  // when its footprint touches a cell flagged next to a wall.
  const Eigen::Vector2d spot(2, 0.3);
  const EdgeCheck near_robot_bad = [spot](const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
    const Eigen::Vector2d p0 = a.head<2>(), ab = c.head<2>() - p0;
    const double t = std::clamp((spot - p0).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
    return (p0 + t * ab - spot).norm() > 0.3;
  };
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  b.frontier(b.chain(root, 8, 0), 50.0);
  ExplorationPlanner p = makePlanner();
  update(p, b.w, at(0, 0), 0.0);  // roadmap built from the origin, all edges accepted
  ASSERT_TRUE(p.hasGoal());
  const size_t edges = p.roadmapEdges().size();
  WindowResult only_root;  // the detector grows nothing here
  only_root.nodes = {node(2, 0.3)};
  only_root.parents = {-1};
  only_root.gains = {0.0};
  p.update(only_root, near_robot_bad, everywhere(), kH, at(2, 0.3), 0.5);
  ASSERT_TRUE(p.hasGoal());
  EXPECT_LT((p.goal() - node(8, 0)).norm(), 1e-9);
  EXPECT_EQ(p.stats().edges_removed, 0);  // the refusals at the robot cut nothing off
  EXPECT_GE(p.roadmapEdges().size(), edges);
}

TEST(ExplorationPlannerRecovery, EdgesTheRobotDroveAreAdded) {
  // Two trees 1.5 m apart that the view does not let connect (it refuses x = 0.75);
  // the robot drives from one to the other anyway: the edge is added.
  const EdgeCheck wall = [](const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
    return (a.x() - 0.75) * (c.x() - 0.75) > 0.0;
  };
  WindowBuilder b;
  b.chain(b.add(0, 0, -1), 0, -2);
  b.frontier(b.chain(b.add(1.5, 0, -1), 1.5, -2), 5.0);
  ExplorationPlanner p = makePlanner();
  update(p, b.w, at(0, 0), 0.0, wall);
  const auto has = [&p](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    for (const auto& e : p.roadmapEdges()) {
      const auto& a = p.roadmapNodes()[size_t(e.first)];
      const auto& c = p.roadmapNodes()[size_t(e.second)];
      if (((a - u).norm() < 1e-9 && (c - v).norm() < 1e-9) || ((a - v).norm() < 1e-9 && (c - u).norm() < 1e-9)) return true;
    }
    return false;
  };
  EXPECT_FALSE(has(node(0, 0), node(1.5, 0)));
  for (int k = 0; k <= 30; ++k) p.command(at(0.05 * k, 0), 0.1 * k, 0.005);
  EXPECT_TRUE(has(node(0, 0), node(1.5, 0)));
}

}  // namespace
}  // namespace explore

namespace explore {
namespace {

TEST(ExplorationPlannerRecovery, AGoalWhosePathIsBlockedIsSkippedForTheNextBest) {
  // Frontier A (high gain) east behind an obstacle at (3, 0) that the view reports
  // after the roadmap was built; frontier B (lower gain) north, free.
  WindowBuilder b;
  const int root = b.add(0, 0, -1);
  b.frontier(b.chain(root, 6, 0), 100.0);
  b.frontier(b.chain(root, 0, 6), 30.0);
  ExplorationPlanner p = makePlanner();
  update(p, b.w, at(0, 0), 0.0);
  EXPECT_LT((p.goal() - node(6, 0)).norm(), 1e-9);
  const EdgeCheck blocked = [](const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
    const Eigen::Vector2d o(3, 0), p0 = a.head<2>(), ab = c.head<2>() - p0;
    const double t = std::clamp((o - p0).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
    return (p0 + t * ab - o).norm() > 0.5;
  };
  // The detector keeps re-adding its tree edge through the obstacle every window.
  for (int k = 1; k <= 3; ++k) {
    update(p, b.w, at(0, 0), 0.5 * k, blocked);
    ASSERT_TRUE(p.hasGoal()) << "window " << k;
    EXPECT_LT((p.goal() - node(0, 6)).norm(), 1e-9) << "window " << k;
  }
}

}  // namespace
}  // namespace explore
