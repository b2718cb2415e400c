// The coverage environment (DESIGN.md §2; paper §3): one episode of N UAVs covering a grid
// under a UGV's coordination. Env is cheap to copy and owns all mutable state; the rules live
// in private functions around the public Choose/Step, which check masks and record metrics.
//
// A step runs in two phases. Decision: UAVs choose in index order with Choose(i, move);
// UAV i sees the targets already chosen by UAVs j < i that it can hear (this is how the
// paper's "target positions of other UAVs" enter the state). Resolution: Step() applies the
// joint action simultaneously — moves into obstacles, onto the same target, or swaps are
// blocked (the UAV hovers, a collision), a move onto a blocked UAV's cell is blocked too
// (fixed point), moves into cells being vacated succeed. Then coverage, obstacle sensing,
// rewards, the CDM exchange through the UGV (and peers), faults and the episode end.
// Step() allocates nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "sert/core/rng.h"
#include "sert/world/grid_map.h"
#include "sert/world/grid_search.h"
#include "sert/world/metrics.h"
#include "sert/world/start_layout.h"
#include "sert/world/world.h"

namespace sert::world {

// What happened to one UAV in the last step.
struct UavStep {
  Move action = Move::kUp;
  bool acted = false;    // alive and chose a move
  bool blocked = false;  // hovered: collision with an obstacle or a UAV
  bool new_cell = false;
  bool overlap = false;
  float reward = 0;
};

class Env {
 public:
  explicit Env(std::shared_ptr<const World> world);

  // Starts an episode: random obstacles, starts and fault schedules flow from `seed`.
  // A first draw that is trapped (start_layout.h) is drawn again from the same stream.
  void Reset(uint64_t seed);

  // ---- decision phase ----
  // Legal moves of UAV i as a bit mask (bit m = Move m): off-grid moves are masked, and known
  // obstacles when rules.mask_known_obstacles is set (unless that would mask every move).
  uint8_t LegalMask(int uav) const;
  // Records UAV i's move for this step. Throws InputError for a masked move, a failed UAV or
  // a second choice. UAVs may choose in any order, but observations show only targets chosen
  // earlier.
  void Choose(int uav, Move move);
  // This step's chosen target of UAV j (kNoPos when not chosen yet or failed).
  Pos PendingTarget(int uav) const { return pending_[static_cast<size_t>(uav)]; }

  // ---- resolution ----
  // Applies the chosen moves; every alive UAV must have chosen. Returns the joint reward.
  float Step();
  // Convenience: Choose every alive UAV in index order, then Step. `joint` has N entries.
  float Step(std::span<const Move> joint);

  // ---- state ----
  const World& world() const { return *world_; }
  int num_uavs() const { return n_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int step() const { return step_; }
  bool done() const { return done_; }
  bool success() const { return metrics_.success; }
  bool truncated() const { return metrics_.truncated; }
  // Terminal for bootstrapping: success or every UAV failed (truncation is not terminal).
  bool terminal() const { return done_ && !metrics_.truncated; }
  float endurance_left() const {
    return 1.0f - static_cast<float>(step_) / static_cast<float>(world_->max_steps());
  }

  Pos pos(int uav) const { return pos_[static_cast<size_t>(uav)]; }
  bool alive(int uav) const { return alive_[static_cast<size_t>(uav)] != 0; }
  int num_alive() const;
  bool connected(int uav) const { return connected_[static_cast<size_t>(uav)] != 0; }
  // Whether UAV i receives what UAV j sends this step (both linked to the UGV, or peers).
  bool Hears(int i, int j) const;
  // Whether the UGV receives UAV j this step (directly or through peers linked to it).
  bool UgvHears(int j) const {
    return group_[static_cast<size_t>(j)] >= 0 && group_[static_cast<size_t>(j)] == ugv_group_;
  }

  // CDM of UAV i: its own observations merged with what it heard (cells are Cell values).
  const uint8_t* cdm(int uav) const { return &cdm_[static_cast<size_t>(uav) * cells_]; }
  // What UAV i gathered itself, never merged (the MADQN observation).
  const uint8_t* self_cdm(int uav) const { return &self_cdm_[static_cast<size_t>(uav) * cells_]; }
  // The UGV's merged CDM (the global state's map).
  const uint8_t* ugv_cdm() const { return ugv_cdm_.data(); }
  // Where UAV i believes UAV j is (kNoPos if j failed); i's own entry is its true position.
  Pos KnownPos(int i, int j) const { return known_pos_[static_cast<size_t>(i * n_ + j)]; }
  // Where the UGV believes UAV j is.
  Pos UgvKnownPos(int j) const { return ugv_pos_[static_cast<size_t>(j)]; }
  Pos ugv_cell() const { return ugv_cell_; }

  // Ground truth.
  const GridMap& truth() const { return truth_; }
  bool Covered(Pos p) const { return covered_[static_cast<size_t>(truth_.Index(p))] != 0; }
  int covered_count() const { return covered_count_; }
  const std::vector<Pos>& starts() const { return starts_; }
  // Cells that need coverage (free and reachable from a start).
  bool NeedsCover(int index) const { return to_cover_[static_cast<size_t>(index)] != 0; }

  const UavStep& last_step(int uav) const { return last_[static_cast<size_t>(uav)]; }
  const EpisodeMetrics& metrics() const { return metrics_; }
  EpisodeMetrics& mutable_metrics() { return metrics_; }

  // Comm-loss schedule of this episode (scripted and drawn), for tests and traces.
  bool InLossWindow(int uav, int step) const;

  // ---- the UGV's prediction layer (SERT-DQN+ shadowing, fault/; paper §4.5.2) ----
  // The UGV may predict where a UAV it cannot hear flies. Predict(j, p) marks cell p covered
  // in j's own prediction layer and makes p the position of j that the UGV broadcasts. At
  // each exchange the UGV sends the UAVs it hears its CDM with the predicted cells of the UAVs
  // it cannot hear marked covered, and the predicted positions in place of the last heard
  // ones. Predictions never enter ugv_cdm() nor travel back up in a UAV's upload; a UAV's
  // layer is dropped at the first exchange where the UGV hears it again, so its true CDM and
  // position replace the prediction and predicted cells that nobody covered read uncovered
  // again in every view the UGV reaches. Until Predict is first called in an episode the
  // exchange runs exactly as without the layer.
  // Throws InputError when `uav` is failed or heard by the UGV, or `p` is off the grid.
  void Predict(int uav, Pos p);
  // Drops UAV `uav`'s prediction layer and predicted position now (the UGV gives up
  // predicting it, e.g. once it turns home): from the next exchange on its predicted cells
  // read uncovered again where nobody covered them, and the UGV believes the position it last
  // heard. Throws InputError for a UAV that does not exist.
  void ClearPrediction(int uav);
  bool Predicted(int uav, int cell) const {
    return prediction_used_ && pred_[static_cast<size_t>(uav * cells_ + cell)] != 0;
  }
  Pos PredictedPos(int uav) const { return pred_pos_[static_cast<size_t>(uav)]; }
  // The UGV's belief of UAV j's position: its prediction if any, else the last one heard.
  Pos UgvBelievedPos(int j) const {
    const Pos p = pred_pos_[static_cast<size_t>(j)];
    return p.Valid() ? p : ugv_pos_[static_cast<size_t>(j)];
  }
  // What the UGV broadcast at the last exchange: ugv_cdm() plus the predicted cells.
  const uint8_t* ugv_broadcast_cdm() const {
    return prediction_used_ ? broadcast_cdm_.data() : ugv_cdm_.data();
  }
  // Whether cell `cell` of UAV i's CDM reads covered only because of a broadcast prediction.
  bool FromPrediction(int uav, int cell) const {
    return prediction_used_ && from_pred_[static_cast<size_t>(uav * cells_ + cell)] != 0;
  }

  // ---- leaving the mission (fault/: a UAV lost too long flies back to the UGV) ----
  // UAV `uav`, standing on the UGV's cell, hands its CDM over to the UGV and leaves the
  // mission: it no longer acts and leaves every view, like a failed UAV, but is not counted
  // as failed. Called between steps; it ends the episode when no UAV is left (the step
  // before keeps its rewards). Throws InputError when it is not alive or not AtUgv.
  void Retire(int uav);
  bool retired(int uav) const { return retired_[static_cast<size_t>(uav)] != 0; }
  // Whether a UAV at `p` is at the UGV: on its cell, or next to it when that cell is blocked.
  bool AtUgv(Pos p) const;

 private:
  void DrawEpisodeLayout(Rng& rng);
  // One draw of the random obstacles and the random starts (DrawEpisodeLayout's attempts).
  void DrawLayoutOnce(Rng& rng, Rng& fixed_obstacle_rng);
  void DrawFaults(Rng& rng);
  void ComputeCellsToCover();
  void ResolveMoves();
  void CoverAndSense(int uav);
  void UpdateLinks();
  void Exchange();
  void MergeGroupWithPredictions(const int* members, int count, bool with_ugv);
  void ExchangeAndFail();
  bool ApplyFailures();  // true when a UAV failed
  void Fail(int uav);
  void FinishEpisodeIfDone();
  void AssignRewards();
  int ReturnLegSteps() const;
  float CoveredFraction() const;

  std::shared_ptr<const World> world_;
  int n_ = 0;
  int rows_ = 0;
  int cols_ = 0;
  int cells_ = 0;

  // Episode state.
  GridMap truth_;
  std::vector<Pos> starts_;
  std::vector<uint8_t> covered_;
  std::vector<uint8_t> to_cover_;
  int covered_count_ = 0;
  double step_return_ = 0;  // this step's joint reward in double (AssignRewards)
  int step_ = 0;
  bool done_ = false;
  Pos ugv_cell_;

  std::vector<Pos> pos_;
  std::vector<Pos> pending_;
  std::vector<Pos> target_;  // resolution scratch
  std::vector<uint8_t> chose_;
  std::vector<uint8_t> alive_;
  std::vector<uint8_t> connected_;
  std::vector<uint8_t> blocked_;
  std::vector<int> group_;  // exchange group of each alive UAV (-1 failed)
  int ugv_group_ = 0;
  int cells_to_cover_ = 0;
  std::vector<int> free_scratch_;
  StartLayoutScratch layout_scratch_;
  std::vector<uint8_t> flies_;  // per UAV: not failed before its first move
  mutable GridBfs bfs_;         // cells to cover, the return leg
  std::vector<uint8_t> cdm_;
  std::vector<uint8_t> self_cdm_;
  std::vector<uint8_t> ugv_cdm_;
  std::vector<Pos> known_pos_;  // [i * N + j]
  std::vector<Pos> ugv_pos_;
  std::vector<UavStep> last_;
  std::vector<uint8_t> retired_;

  // The UGV's prediction layer (see Predict).
  bool prediction_used_ = false;    // Predict was called in this episode
  std::vector<uint8_t> pred_;       // [j * cells + c]: the UGV predicts j covered c
  std::vector<Pos> pred_pos_;       // per UAV, kNoPos: no prediction
  std::vector<uint8_t> from_pred_;  // [i * cells + c]: c is covered in CDM_i by a prediction only
  std::vector<uint8_t> broadcast_cdm_;
  std::vector<uint8_t> merge_scratch_;
  std::vector<uint8_t> overlay_scratch_;

  // Fault schedule of the episode.
  struct Window {
    int uav;
    int start;
    int end;
  };
  std::vector<Window> loss_windows_;
  std::vector<int> fail_at_step_;      // per UAV, -1 none
  std::vector<int> fail_after_cells_;  // per UAV, -1 none

  EpisodeMetrics metrics_;
};

}  // namespace sert::world
