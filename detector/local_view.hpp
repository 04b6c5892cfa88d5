#pragma once
// A local 2.5D view of the 3D map for detection and planning: per x,y cell of a
// window, the traversable surface nearest to the robot's current level (so that
// the floor above or below is not taken for this one), with slope and clearance.
#include "detector/map.hpp"
#include "detector/types.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

namespace explore {

// Defaults: CMU vehicle (footprint 0.6 x 0.6 m, sensor 0.75 m) and DSVP terrain checks.
struct TerrainParams {
  double sensor_height = 0.75;      // m; CMU vehicle: node z = surface + 0.75
  double footprint_radius = 0.35;   // m; turning circle: checked where the robot may turn in place
                                    // (nodeValid, zero-length edges); half of the 0.6 m footprint plus margin
  // The body, checked along edges oriented with them (CMU vehicle 0.6 x 0.6 m).
  double body_length = 0.6;         // m
  double body_width = 0.6;          // m
  double body_margin = 0.075;       // m per side: the body fits an 0.8 m gap with 0.1 m a side (the
                                    // safety layer's clearance) and not an 0.7 m one (5 cm a side)
  double obstacle_height = 0.2;     // m above the surface that counts as an obstacle (step)
  double vehicle_height = 1.0;      // m of overhead clearance the vehicle needs
  double max_slope_deg = 25.0;      // deg; the vehicle holds 25 deg (VehicleParams). 20 deg ramps and
                                    // hills read above 22 deg in places in the plane fit of the voxel
                                    // staircase: at 22 no tree grew up the hillside's 20 deg slope in
                                    // 120 s (ada, dsvp), at 25 DSVP's did (measured here)
  double max_step = 0.25;           // m; largest surface height jump between neighbours
  bool tall_neighbour_is_step = false;  // false: a neighbour whose surface is more than vehicle_height
                                    // above a cell is an obstacle (a jamb or shelf whose top reads as a
                                    // surface), kept off by the body check, not a step for the floor
                                    // beside it; true: a step that makes the cell untraversable (the
                                    // rule before). Corridor/Ada seed 6: the floor cells of a 2 m door
                                    // beside a jamb read 1.80 m refused the body there (logged);
                                    // corridor, 10 seeds: coverage Ada 0.893 -> 0.920, DSVP 0.927 -> 0.955
  // Our option (off by default; needs obstacle_grid.walls: points): a cell refused for its
  // height (a chair's or a desk's top, or the floor beside one: a step) where the fine
  // obstacles hold points in it or beside it is left to them, as obstacle columns are. Why:
  // such a cell and the ring of floor beside it made a 0.5 m chair read 1.1-1.5 m wide on
  // the view's 0.3 m cells, and in the office's furnished rooms the edges past chairs and
  // desks were refused one by one (logged: Ada seed 1, 600 s, stood in a room from 118 s
  // with every edge out of it refused).
  bool fine_steps = false;
  double search_up = 1.5;           // m above the reference level to look for a surface
  // m; 0 (default): the flat band. Above search_up, farther from the robot, the upward
  // band may follow the steepest drivable slope: where the flat band finds no surface and
  // the column is no obstacle (no occupied voxel at the vehicle's level: a trunk or a wall
  // whose top is in reach stays one), a surface up to r tan(max_slope_deg), at most
  // search_up_far, above the reference level is taken (r: the column's distance from
  // the robot; a surface higher than that cannot be reached by driving there). Our option,
  // off: on the hillside's 20 deg slope it took the robot over the crest in 5 of 6 runs
  // (1800 s, seeds 1-3: coverage 0.99 against 0.75-0.91 off, 1 of 6 over the crest), but
  // in the forest it cost Ada coverage in all 5 seeds (mean 0.951 -> 0.919; DSVP 0.946 ->
  // 0.943), the Table I world (README, Known limits).
  double search_up_far = 0.0;
  double search_down = 2.0;         // m below the reference level to look for a surface
  // m; 0 (default): each column takes the surface nearest the reference level (the flat
  // band). Our option: the surfaces also follow the ground outward from the robot's level,
  // up to this far above or below it. The cells at the robot's level (within a step of it)
  // keep their surface; from them, a neighbour (no obstacle) takes the surface of its
  // column nearest theirs where one lies within a step, whatever the band says, and so on
  // (a flood fill in a fixed order). Up a ramp or a hill the view goes on past the band
  // (search_up 1.5 m ended it 4 m up the hillside's 20 deg slope, and no node was sampled
  // higher); once the robot is off the level below, a deck's columns beyond the ramp's
  // top take the deck, not the floor under it (which had read as a 41-63 deg slope at the
  // garage ramp's crest).
  double follow_ground = 0.0;
  // Our option, off (with follow_ground): where the follow finds no surface within a step,
  // a free voxel that held a hit (with hit_surfaces) within a step is the ground; else, a
  // neighbour whose voxel at that height is unknown (or occupied with unknown above: a
  // slab seen from below), with nothing occupied within the vehicle's height above it (a
  // parked car over its unseen floor stays a car), is left unknown, and the flood goes on
  // through it at that height, so that a surface another way of the flood brings from
  // another level does not take it (nor the cells beyond it). Why (logged: garage, DSVP
  // seeds 2 and 3, with the multi-level file): beyond the ramp's crest deck 1's 0.3 m slab
  // was voted free (its hits only in the hit record, which the follow did not read) and its
  // top was not seen from the ramp, so those columns took the floor under the deck, 3.5 m
  // lower, reached round the ramp's walls; the crest read as a cliff and the robot turned
  // back 3-4 m before it.
  bool follow_unseen = false;
  // With follow_unseen, the car rule: a column with something occupied within the vehicle's
  // height above the unseen ground is not left unknown (a parked car over its unseen floor
  // keeps its roof, a step). Where the scan for it starts: "ground", the ground's own voxel
  // (the first form); "above", the voxel above it (a slope rising into the ground's voxel
  // is no car); "none", no car rule. Why the rule (logged: garage, Ada seed 6, with the
  // multi-level file): without it the follow went on under the parked cars and the robot
  // stood `stuck` among them at 257 s. Measured (README): from the ground's voxel the rule
  // takes 20 deg slopes for cars (the ground rising into that voxel along a chain of unseen
  // cells) and hillside runs stranded on the slope; from the voxel above it fewer garage
  // runs climbed; the multi-level file has "none".
  std::string follow_unseen_cars = "ground";
  // Our option, off: where a column holds no surface in the band (and is no obstacle), a
  // free voxel that held a LiDAR hit (OccupancyMap::hits; the run records them when this
  // is on), with free above, is taken for one. At 0.35 m a garage deck's 0.3 m slab lies
  // in two voxels that are both more air than slab, and both are voted free by the rays
  // passing through them, so the deck beyond a ramp's crest had no surface in the view
  // (README, Known limits).
  bool hit_surfaces = false;
  double window_margin = 5.0;       // m beyond the detector window that the view covers
  double slope_radius = 0.9;        // m; plane-fit neighbourhood for the slope (averages out
                                    // the voxel staircase of a ramp)
  bool incremental = true;          // reuse the last build's columns that the map did not change
                                    // (the same view as a rebuild, tested; false: rebuild in full)

  template <class V>
  void visit(V& v) {
    v("sensor_height", sensor_height);
    v("footprint_radius", footprint_radius);
    v("body_length", body_length);
    v("body_width", body_width);
    v("body_margin", body_margin);
    v("obstacle_height", obstacle_height);
    v("vehicle_height", vehicle_height);
    v("max_slope_deg", max_slope_deg);
    v("max_step", max_step);
    v("tall_neighbour_is_step", tall_neighbour_is_step);
    v("fine_steps", fine_steps);
    v("search_up", search_up);
    v("search_up_far", search_up_far);
    v("search_down", search_down);
    v("follow_ground", follow_ground);
    v("follow_unseen", follow_unseen);
    v("follow_unseen_cars", follow_unseen_cars);
    v("hit_surfaces", hit_surfaces);
    v("window_margin", window_margin);
    v("slope_radius", slope_radius);
    v("incremental", incremental);
  }
};

struct SurfaceCell {
  bool known = false;        // a surface was found: known free space starting above an
                             // occupied or unknown voxel
  float z = 0.0f;            // surface height (where that free space starts)
  float slope_deg = 0.0f;    // local slope from neighbouring cells
  float clearance = 0.0f;    // free height above the surface up to the first obstacle
  bool traversable = false;  // known, slope ok, clearance ok, no step to a neighbour
  bool obstacle = false;     // no surface, but occupied voxels at vehicle level (a wall)
  bool inferred = false;     // surface is free space above an unknown voxel (not a hit)
  bool from_hits = false;    // surface is a free voxel that held a hit (hit_surfaces)
};

// Obstacles finer than the view's cells (in a run: the safety layer's 0.1 m grid of raw
// LiDAR hits): true when one lies in the rectangle centred at c, unit axis u, half extents
// hl along u and hw across.
using FineObstacles =
    std::function<bool(const Eigen::Vector2d& c, const Eigen::Vector2d& u, double hl, double hw)>;

// Whether the fine obstacles hold one within the axis-aligned box lo..hi (x,y).
using FineCover = std::function<bool(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi)>;

class LocalView {
 public:
  LocalView(const TerrainParams& params = {}) : params_(params) {}

  // Edges are also checked against these (the body swept along the edge): at 0.3 m
  // voxels the view alone cannot tell an 0.8 m doorway from a 0.5 m one.
  void setFineObstacles(FineObstacles f) { fine_ = std::move(f); }
  // With this too, an obstacle column that holds fine obstacles is left to them: the body
  // check reads them where it would read the column's centre (ObstacleGridParams::walls).
  void setFineWalls(FineCover f) { fine_walls_ = std::move(f); }

  // Rebuild over `area` (x,y) around the reference height ref_z (the robot's ground contact).
  // `standing`: where the robot stands, if it does: the known cells under its footprint
  // at about its level count as traversable (it stands on them), unless obstacles.
  void build(const OccupancyMap& map, const Rect& area, double ref_z,
             const std::optional<Eigen::Vector2d>& standing = std::nullopt);

  const TerrainParams& params() const { return params_; }
  // How the builds filled their columns (TerrainParams::incremental).
  struct BuildStats {
    long rebuilds = 0;      // builds that descended over the whole box
    long incremental = 0;   // builds that reused the last one's unchanged columns
    long tiles_filled = 0;  // 8 x 8 column tiles descended into by incremental builds
    long tiles_total = 0;   // tiles of those builds' boxes
    long hit_surfaces = 0;  // cells whose surface came from the hits (hit_surfaces)
    long followed = 0;      // cells whose surface the ground's follow changed (follow_ground)
    long unknown_ground = 0;  // cells the follow left unknown, its ground unseen (follow_unseen)
  };
  const BuildStats& buildStats() const { return stats_; }
  const Rect& area() const { return area_; }
  double cellSize() const { return cell_; }

  // Surface height at x,y (ground level), or nullopt where unknown / outside.
  std::optional<double> surfaceHeight(double x, double y) const;
  const SurfaceCell* cell(double x, double y) const;
  // A node is valid where its footprint (the turning circle) is traversable. p is (x, y, any z).
  bool nodeValid(const Eigen::Vector3d& p) const;
  // The body (length x width plus margin) centred at q, heading along unit vector u, is on
  // traversable cells: none it covers (cell centre inside) is an obstacle or known untraversable,
  // and at least one is known traversable.
  bool bodyValid(const Eigen::Vector2d& q, const Eigen::Vector2d& u) const;
  // An edge is traversable when the body oriented along it is valid at every step, and
  // slope/step limits hold. A zero-length edge (a, a) checks the turning circle: nodeValid(a).
  bool edgeTraversable(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  // Node position for x,y: surface + sensor height, or nullopt.
  std::optional<Eigen::Vector3d> nodeAt(double x, double y) const;
  // Largest surface height jump accepted between neighbouring cells: max_step, but at
  // least one voxel (a ramp's surface is a staircase of voxel-high steps).
  double stepLimit() const;

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  // Cell by index (0 <= ix < nx, 0 <= iy < ny); centre at cellCentre(ix, iy).
  const SurfaceCell& at(int ix, int iy) const { return cells_[std::size_t(iy) * nx_ + ix]; }
  Eigen::Vector2d cellCentre(int ix, int iy) const;

 private:
  TerrainParams params_;
  FineObstacles fine_;
  FineCover fine_walls_;
  Rect area_;
  double cell_ = 0.3;
  double inv_cell_ = 1.0 / 0.3;
  int nx_ = 0, ny_ = 0;
  std::vector<SurfaceCell> cells_;
  long kx0_ = 0, ky0_ = 0;                      // grid index of cell (0,0), octree-aligned
  std::vector<std::pair<int, int>> footprint_;  // cell offsets within footprint_radius
  std::vector<int> footprint_lin_;              // the same as offsets into cells_
  mutable std::vector<double> surface_;         // footprint surface memo per cell, NaN: none
  int footprint_reach_ = 0;                     // largest |dx|, |dy| of the footprint
  std::vector<std::uint8_t> column_;            // per-column voxel states of the last build
  // What column_ holds (the last build), for the incremental fill.
  struct LastBuild {
    bool valid = false;
    std::uint64_t map = 0, revision = 0;  // OccupancyMap::instance(), revision() at the build
    long kx0 = 0, ky0 = 0;
    int nx = 0, ny = 0;
    long kz0 = 0;
    int nz = 0;
    double cell = 0;
  } last_;
  std::vector<std::uint8_t> last_column_;       // scratch: the build before, being reused
  std::vector<std::uint32_t> changes_;          // scratch: columns the map changed since
  std::vector<std::uint8_t> dirty_, tiles_;     // scratch: changed columns, tiles to fill
  BuildStats stats_;
  std::vector<double> sat_;                     // scratch: summed-area tables for the slope fit
  // Scratch for follow_ground: each column's surfaces (voxel index of the top voxel below
  // the free space, clearance), at most kMaxCandidates per column, top first.
  static constexpr int kMaxCandidates = 8;
  struct Candidate {
    int k = -1;
    float clear = 0.0f;
  };
  std::vector<Candidate> cand_;
  std::vector<std::uint8_t> ncand_;
  std::vector<std::uint8_t> flood_;
  std::vector<float> carry_;  // follow_unseen: the height a cell left unknown passes on
  std::vector<int> queue_;
  void followGround(long kz0, int nz, double ref_z, const octomap::OcTree* hits);

  bool index(double x, double y, int& ix, int& iy) const;
  void fillColumns(const OccupancyMap& map, long kz0, int nz);
  // Surface under the footprint at x,y: the cell's, else the mean of the known traversable
  // cells within the footprint.
  std::optional<double> footprintSurface(double x, double y) const;
  // The same for cell (ix, iy) of the grid, memoised in surface_ (computeFootprintSurface
  // on first use, NaN where there is none). Not thread safe (as the detectors).
  std::optional<double> footprintSurfaceAt(int ix, int iy) const;
  std::optional<double> computeFootprintSurface(int ix, int iy) const;
  bool nodeValidAt(int ix, int iy) const;
  int hitSurface(const octomap::OcTree& hits, int ix, int iy, long kz0, int nz, const std::uint8_t* col, double zlo,
                 double zhi, double ref_z, double& clear_out) const;
  // The footprint around (ix, iy) lies inside the grid.
  bool interior(int ix, int iy) const;
};

}  // namespace explore
