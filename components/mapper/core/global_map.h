#pragma once

// The global occupancy map: submaps (each a 2D grid in its keyframe's frame) placed at their keyframes'
// optimized poses and fused by summing log-odds into one grid in the map frame. Every global cell inside a
// placed submap's footprint samples the submap cell it falls in (inverse mapping: no holes under rotation).
// When the pose graph moves keyframes the submaps that moved are drawn again (each submap's contribution
// is kept, in fixed point, and taken out of the fused sums before it is drawn at its new pose; the sums
// are integers, so the result does not depend on the order of the updates: it equals a render from
// scratch). A submap whose keyframe was marginalized away keeps the last pose it had. Export as map_server PGM + YAML
// (Nav2's map_server and map_saver conventions).

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "components/common/core/config.h"
#include "components/grid/core/occupancy_grid.h"
#include "components/pose_graph/core/se2.h"

namespace ralc::checkpoint {
class MapState;
}

namespace ralc::mapper {

using pose_graph::Pose2;

using GridData = grid::OccupancyGrid;

struct MapperOptions {
  double resolution_m = 0.05;
  double max_log_odds = 6.0;         // clamp of the fused log-odds (|l| <= this)
  double occupied_threshold = 0.65;  // map_server's occupied_thresh
  double free_threshold = 0.196;     // map_server's free_thresh
  double move_epsilon_m = 0.005;     // a keyframe that moved less than this (and 0.002 rad) does not re-render
  static const common::config::Schema<MapperOptions>& Schema();
};

struct SubmapIn {
  std::uint64_t submap_id = 0;
  std::uint64_t keyframe_id = 0;
  GridData grid;  // in the keyframe's frame
};

class GlobalMap {
 public:
  explicit GlobalMap(const MapperOptions& options);

  // Adds or replaces a submap (by id). std::invalid_argument, nothing changed, when its grid is malformed
  // (sizes, a cell size outside grid::ValidResolution, an origin beyond 10,000 km) or its keyframe's pose
  // would put it where the placed submaps span more than kMaxRenderCells.
  void AddSubmap(SubmapIn s);
  // The keyframes' optimized poses (T_map_keyframe); true when any placed submap moved. With
  // `complete` (the whole pose graph), a keyframe known before and missing now was marginalized: it is
  // attached, rigidly, to the nearest of `anchors` (the graph's region anchors; all of `poses` when
  // none) and moves with it from then on (a completed region moves as a whole; the pose graph places its
  // marginalized keyframes the same way). std::invalid_argument, nothing changed, when the poses would
  // place the submaps over more than kMaxRenderCells (a pose graph gone wrong, or a hostile one).
  bool SetKeyframePoses(const std::map<std::uint64_t, Pose2>& poses, bool complete = false,
                        const std::set<std::uint64_t>& anchors = {});

  // Renders the fused grid if anything changed since the last call (nullopt otherwise, unless `force`).
  std::optional<GridData> Render(bool force = false);
  const GridData& last() const { return last_; }

  std::size_t submap_count() const { return submaps_.size(); }
  std::size_t placed_count() const;

  // The whole state for a checkpoint (checkpoint.proto's MapState; global_map_checkpoint.cc): submaps
  // with where they were placed, the keyframe poses, the attachments, and the last render. A map with the
  // same options restored from it renders and goes on as this one.
  void Snapshot(checkpoint::MapState* out) const;
  // Replaces the state. std::invalid_argument, nothing changed, when `s` is malformed.
  void Restore(const checkpoint::MapState& s);
  // Where the keyframes are (their last poses and the marginalized ones' attachments) without the
  // submaps: what a restarted mapper needs besides the submaps it gets again from mapping/submap's
  // history, to place the submaps of keyframes the pose graph no longer has (docs/faults.md). Restore
  // replaces the keyframes and attachments only; std::invalid_argument, nothing changed, when malformed.
  void SnapshotPlacement(checkpoint::MapState* out) const;
  void RestorePlacement(const checkpoint::MapState& s);
  std::size_t attached_count() const { return attached_.size(); }

  // The most cells a render may span: 100 million, 0.25 km^2 at 5 cm (a 500 m x 500 m site, 250 times
  // the largest building explored here). AddSubmap, SetKeyframePoses and Restore refuse what would make
  // the placed submaps span more; the fused sums behind the render are kept within it too. At the bound
  // the mapper holds about 0.8 GB (7 bytes a cell, and the sums twice while they grow); at 400 million
  // it was 3.1 GB, which a corrupt checkpoint could ask for (fuzz_checkpoint_state, out of memory).
  static constexpr std::uint64_t kMaxRenderCells = 100'000'000;
  // Cells the fused sums hold now (for tests: bounded by kMaxRenderCells whatever the history of moves).
  std::size_t sum_cells() const { return sums_.logodds.size(); }

 private:
  // std::invalid_argument when submap `id`'s grid is malformed: sizes that disagree, a cell size outside
  // grid::ValidResolution, an origin beyond 10,000 km (or not finite).
  static void CheckGrid(const GridData& g, std::uint64_t id);
  // A submap's log-odds resampled into global cells: the rectangle [col0, col0 + width) x [row0, row0 +
  // height) of absolute cell indices (cell (c, r) spans [c, c + 1) x [r, r + 1) times the resolution),
  // log-odds times kFixedPoint, kUnknown where the submap says nothing.
  struct Contribution {
    std::int64_t col0 = 0, row0 = 0;
    int width = 0, height = 0;
    std::vector<std::int16_t> cells;
  };
  struct Entry {
    SubmapIn submap;
    std::optional<Pose2> pose;          // where it was last placed
    std::optional<Contribution> drawn;  // what it adds to the sums now
    bool stale = true;                  // its grid or pose changed since it was drawn
  };
  // The fused sums over a rectangle of absolute cells that grows as submaps need.
  struct Sums {
    std::int64_t col0 = 0, row0 = 0;
    int width = 0, height = 0;
    std::vector<std::int32_t> logodds;  // times kFixedPoint
    std::vector<std::uint16_t> count;   // submaps that know the cell
  };
  Contribution Draw(const Entry& e) const;
  void Apply(const Contribution& c, int sign);
  // Makes room in the sums for `c`: grows them to the union (with a margin), or, when the union with what
  // they covered before would exceed kMaxRenderCells, rebuilds them around the drawn contributions and `c`.
  void MakeRoom(const Contribution& c);
  void Redraw();  // brings the sums up to date with every entry

  Sums sums_;
  MapperOptions options_;
  std::map<std::uint64_t, Entry> submaps_;
  // Cells of the union of the placed submaps' footprints (what Render allocates).
  double SpannedCells(const std::map<std::uint64_t, Entry>& submaps) const;
  // std::invalid_argument when `cells` is more than kMaxRenderCells; `what` says what would have done it.
  static void CheckSpan(double cells, const std::string& what);
  std::map<std::uint64_t, Pose2> keyframes_;
  struct Attachment {
    std::uint64_t to = 0;
    Pose2 relative;
  };
  std::map<std::uint64_t, Attachment> attached_;  // marginalized keyframes
  // A state's keyframe poses and attachments, into the maps given; std::invalid_argument for a pose that
  // is not finite.
  static void ReadPlacement(const checkpoint::MapState& s, std::map<std::uint64_t, Pose2>* keyframes,
                            std::map<std::uint64_t, Attachment>* attached);
  bool dirty_ = false;
  GridData last_;
};

// Writes map_server files: `<stem>.pgm` (P5: 0 occupied, 254 free, 205 unknown) and `<stem>.yaml`
// (image, resolution, origin, negate 0, occupied_thresh, free_thresh, mode trinary). InputError when a file
// cannot be written.
void ExportMapServer(const GridData& grid, const std::string& stem, const MapperOptions& options);

}  // namespace ralc::mapper
