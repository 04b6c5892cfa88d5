// The real autonomy of a run: a frontier detector (Ada or DSVP) and the
// exploration planner, on a local 2.5D view rebuilt each planning cycle.
#include "detector/ada_detector.hpp"
#include "detector/dsvp_detector.hpp"
#include "detector/gain.hpp"
#include "detector/local_view.hpp"
#include "planner/exploration_planner.hpp"
#include "planner/obstacle_grid.hpp"
#include "planner/safety_filter.hpp"
#include "sim/episode.hpp"
#include "sim/render.hpp"

#include <algorithm>
#include <chrono>

namespace explore {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

class ExplorationAutonomy : public Autonomy {
 public:
  ExplorationAutonomy(const Config& c, std::unique_ptr<FrontierDetector> detector, const Rect& bounds)
      : detector_(std::move(detector)),
        goal_cadence_(c.episode.window_cadence == "goal"),
        min_interval_s_(c.episode.goal_min_interval_s),
        bounds_(bounds),
        planner_(c.planner, c.follower),
        view_(c.terrain),
        grid_(c.obstacle_grid, bounds),
        safety_(c.safety, SafetyBody{c.vehicle.length, c.vehicle.width, c.vehicle.max_accel, c.vehicle.max_speed,
                                           c.vehicle.body_height}),
        // The view covers every window either detector can choose: Ada's window is
        // the rectangle of the scan points within the mapping range, DSVP's is
        // +-half_extent; plus the terrain margin for edges leaving the window.
        half_(std::max(c.rrt.mapping_range, c.dsvp.half_extent) + c.terrain.window_margin),
        fresh_(c.planner.relocation_gain == "fresh"),
        fresh_gain_(c.gain) {
    // Fresh relocation gains count the voxels inside the exploration bounds (no window).
    GainWindow w;
    w.lo.head<2>() = bounds.min;
    w.hi.head<2>() = bounds.max;
    fresh_gain_.setWindow(w);
    // Edges are checked against the raw hits too (walls to 0.1 m, not the map's 0.3 m voxels).
    view_.setFineObstacles([this](const Eigen::Vector2d& q, const Eigen::Vector2d& u, double hl, double hw) {
      return grid_.anyInRect(q, u, hl, hw);
    });
    if (c.planner.centre_shift > 0.0) {
      const double reach = c.planner.centre_enough;
      planner_.setClearance([this, reach](const Eigen::Vector2d& p) { return grid_.distanceToNearest(p, reach); });
    }
    if (grid_.pointWalls())
      view_.setFineWalls([this](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) { return grid_.anyCellIn(lo, hi); });
  }

  std::optional<WindowRecord> plan(const PlanningInput& in) override {
    WindowRecord rec;
    auto t0 = Clock::now();
    Rect area;
    area.min = in.robot.position.head<2>() - Eigen::Vector2d(half_, half_);
    area.max = in.robot.position.head<2>() + Eigen::Vector2d(half_, half_);
    // Outside the exploration bounds nothing is valid: the forest's ground goes on
    // 5 m past them and ends in a drop.
    area = area.intersect(bounds_);
    // The view is rebuilt every planning period whatever the cadence: the safety
    // layer checks every command against it.
    view_.build(in.map, area, in.robot.position.z(), Eigen::Vector2d(in.robot.position.head<2>()));
    rec.view_ms = msSince(t0);
    view_s_ += rec.view_ms / 1000.0;
    // Only within this call: the map is this cycle's.
    struct FreshGainScope {
      ExplorationPlanner& p;
      ~FreshGainScope() { p.setFreshGain(nullptr); }
    } scope{planner_};
    if (fresh_)
      planner_.setFreshGain([this, &in](const Eigen::Vector3d& q) { return fresh_gain_.gain(in.map, q); });
    if (!windowDue(in.time_s)) {
      // Between windows the graph planner keeps driving to its goal on the roadmap as
      // the view changes (DSVP's graph planner replans its path continuously): the same
      // update with no new tree, so blocked edges are found and the path is replanned.
      t0 = Clock::now();
      planner_.update(WindowResult{}, view_, in.robot, in.time_s);
      command_s_ += msSince(t0) / 1000.0;
      return std::nullopt;
    }

    t0 = Clock::now();
    window_ = detector_->detect(DetectorInput{in.map, view_, in.scan, in.robot, explore_direction_});
    rec.detector_ms = msSince(t0);
    rec.stats = window_.stats;
    has_window_ = true;
    last_window_s_ = in.time_s;

    t0 = Clock::now();
    planner_.update(window_, view_, in.robot, in.time_s);
    rec.planner_ms = msSince(t0);
    // DSVP's exploration direction: from where the robot was to the goal it chose.
    if (planner_.hasGoal() && planner_.stats().goal_changes > 0) {
      const Eigen::Vector2d d = (planner_.goal() - in.robot.position).head<2>();
      if (d.norm() > 1e-6) explore_direction_ = d.normalized();
    }
    const PlannerStats& ps = planner_.stats();
    rec.roadmap_nodes = static_cast<long>(planner_.roadmapNodes().size());
    rec.local_frontiers = ps.local_frontiers;
    rec.remembered_frontiers = ps.frontiers_remembered;
    rec.has_goal = planner_.hasGoal();
    rec.relocating = ps.relocating;
    return rec;
  }

  VelocityCommand command(const Pose& robot, double time_s, double dt) override {
    const auto t0 = Clock::now();
    VelocityCommand c = planner_.command(robot, time_s, dt);
    // Before the first planning cycle there is no view: the planner has no goal yet.
    if (has_window_) c = safety_.filter(view_, &grid_, robot, c, dt);
    command_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
    return c;
  }

  void observe(const Scan& scan, const Pose& robot) override { grid_.insert(scan, robot.position.z()); }

  bool complete() const override { return planner_.status() == PlannerStatus::Complete; }
  bool stuck() const override { return planner_.status() == PlannerStatus::Stuck; }
  std::string endReason() const override { return planner_.statusReason(); }
  std::vector<Eigen::Vector3d> frontiersLeft() const override { return planner_.frontiersLeft(); }
  std::vector<Eigen::Vector3d> abandonedGoals() const override { return planner_.blacklist(); }
  long goalsAbandoned() const override { return planner_.goalsAbandoned(); }
  std::optional<Eigen::Vector3d> goal() const override {
    return planner_.hasGoal() ? std::optional<Eigen::Vector3d>(planner_.goal()) : std::nullopt;
  }
  long safetyVetoes() const override { return safety_.stats().vetoed; }
  const WindowResult* lastWindow() const override { return has_window_ ? &window_ : nullptr; }
  double commandSeconds() const override { return command_s_; }
  double viewSeconds() const override { return view_s_; }
  void viewBuildStats(StageTimes& t) const override {
    const LocalView::BuildStats& b = view_.buildStats();
    t.view_rebuilds = b.rebuilds;
    t.view_incremental = b.incremental;
    t.view_tiles_filled = b.tiles_filled;
    t.view_tiles_total = b.tiles_total;
  }

 private:
  // episode.window_cadence: "period" runs a window every planning period; "goal"
  // (DSVP's exploration loop, exploration_with_graph_planner.cpp: plan, send the
  // goal, wait dtime, then wait while the graph planner is on its way) only when
  // the planner has no goal (reached or abandoned), at least min_interval_s after the
  // last window.
  bool windowDue(double time_s) const {
    if (!goal_cadence_ || !has_window_) return true;
    return !planner_.hasGoal() && time_s - last_window_s_ >= min_interval_s_ - 1e-9;
  }

  std::unique_ptr<FrontierDetector> detector_;
  bool goal_cadence_;
  double min_interval_s_;
  double last_window_s_ = 0.0;
  std::optional<Eigen::Vector2d> explore_direction_;
  Rect bounds_;
  ExplorationPlanner planner_;
  LocalView view_;
  ObstacleGrid grid_;
  SafetyFilter safety_;
  double half_;
  bool fresh_;                  // planner.relocation_gain "fresh"
  GainEvaluator fresh_gain_;    // its gains, on the octree (no per-window cache)
  WindowResult window_;
  bool has_window_ = false;
  double command_s_ = 0;
  double view_s_ = 0;  // every build, not only the windows' (windows.csv has those)
};

}  // namespace

const std::vector<std::string>& detectorList() {
  static const std::vector<std::string> names = {"ada", "dsvp", "ada-window", "ada-sampling"};
  return names;
}

std::string detectorNames() {
  std::string s;
  for (const std::string& n : detectorList()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::unique_ptr<Autonomy> makeExplorationAutonomy(const Config& c, const std::string& detector,
                                                  std::uint64_t seed, const Rect& bounds) {
  const std::uint64_t s = deriveSeed(seed, kDetectorSeedStream);
  std::unique_ptr<FrontierDetector> d;
  if (detector == "ada") {
    d = makeAdaDetector(c.ada, c.rrt, c.gain, s);
  } else if (detector == "dsvp") {
    d = makeDsvpDetector(c.dsvp, c.rrt, c.gain, s);
  } else if (detector == "ada-window") {
    AdaVariant v;
    v.uniform_sampling = true;
    d = makeAdaDetector(c.ada, c.rrt, c.gain, s, v);
  } else if (detector == "ada-sampling") {
    AdaVariant v;
    v.fixed_window = true;
    v.fixed_half_extent = c.dsvp.half_extent;
    d = makeAdaDetector(c.ada, c.rrt, c.gain, s, v);
  } else {
    throw EpisodeError("unknown detector '" + detector + "' (expected one of " + detectorNames() + ")");
  }
  return std::make_unique<ExplorationAutonomy>(c, std::move(d), bounds);
}

EpisodeSummary runExploration(const World& world, const Config& config, const EpisodeOptions& options) {
  Rect bounds;
  bounds.min = world.bounds.min().head<2>();
  bounds.max = world.bounds.max().head<2>();
  auto autonomy = makeExplorationAutonomy(config, options.detector, options.seed, bounds);
  std::unique_ptr<Renderer> renderer;
  // Always: the final snapshot is written even with episode.snapshot_every_s 0.
  renderer = makeOsmesaRenderer(world, config.render);
  return runEpisode(world, config, options, *autonomy, renderer.get());
}

}  // namespace explore
