// The coverage environment (DESIGN.md §2; paper §3): one episode of N UAVs covering a grid
// under a UGV's coordination. Env is cheap to copy and owns all mutable state; it keeps the
// OpenSpiel-style checked entry points (Choose, Step) and delegates each rule to the part
// named after it:
//   episode_layout.h        the map with random obstacles and the starts (§2 Starts; paper §5.1)
//   moves_and_collisions.h  legal moves and the joint move resolution (§2 Moves; paper §3.1)
//   sensing.h               coverage and obstacle sensing (§2 Obstacles; paper §3.1.1)
//   radio_links.h           UGV and peer links, exchange groups (§2 Communication; paper §5.1)
//   map_merge.h             the CDM and position exchange (§2 Communication; paper §3.1.1)
//   prediction_layer.h      the UGV's SERT-DQN+ predictions (DESIGN.md §5; paper §4.5.2)
//   faults.h                comm-loss windows and failures (§2 Faults; paper §5.7)
//   rewards.h               the reward table (§2 Rewards; paper §3.2.3)
//   episode_end.h           the episode end, mission time and metrics (§2; paper §3.1.2-3.1.3)
//
// A step runs in two phases. Decision: UAVs choose in index order with Choose(i, move);
// UAV i sees the targets already chosen by UAVs j < i that it can hear (this is how the
// paper's "target positions of other UAVs" enter the state; others_view.h). Resolution:
// Step() applies the joint action simultaneously — moves into obstacles, onto the same
// target, or swaps are blocked (the UAV hovers, a collision), a move onto a blocked UAV's
// cell is blocked too (fixed point), moves into cells being vacated succeed. Then coverage,
// obstacle sensing, rewards, the CDM exchange through the UGV (and peers), faults and the
// episode end. Step() allocates nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "sert/core/rng.h"
#include "sert/world/episode_end.h"
#include "sert/world/episode_layout.h"
#include "sert/world/faults.h"
#include "sert/world/grid_map.h"
#include "sert/world/map_merge.h"
#include "sert/world/metrics.h"
#include "sert/world/moves_and_collisions.h"
#include "sert/world/prediction_layer.h"
#include "sert/world/radio_links.h"
#include "sert/world/rewards.h"
#include "sert/world/sensing.h"
#include "sert/world/world.h"

namespace sert::world {

// UavStep (what happened to one UAV in the last step) is in rewards.h.

class Env {
 public:
  explicit Env(std::shared_ptr<const World> world);

  // How exchanges merge maps (map_merge.h; the results are the same): tests and benches
  // compare the logged cells with whole maps.
  void SetMergeMode(MergeMode mode) { maps_.set_merge_mode(mode); }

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
  // Records UAV i's move whether or not the mask allows it (sert.parallel_env's non-strict
  // step; the command line's plans go through Choose). A masked move is a blocked move: one
  // into a known obstacle resolves as any move into an obstacle; one off the grid hovers, gets
  // the collision reward and counts as an obstacle collision (the grid's edge is a wall, and
  // nothing is sensed). Throws InputError as Choose does otherwise.
  void ChooseUnmasked(int uav, Move move);
  // This step's chosen target of UAV j (kNoPos when not chosen yet or failed).
  Pos PendingTarget(int uav) const { return moves_.pending(uav); }

  // ---- resolution ----
  // Applies the chosen moves; every alive UAV must have chosen. Returns the joint reward.
  float Step();
  // Convenience: Choose every alive UAV in index order, then Step. `joint` has N entries.
  float Step(std::span<const Move> joint);

  // ---- state ----
  const World& world() const { return *world_; }
  int num_uavs() const { return n_; }
  int rows() const { return world_->rows(); }
  int cols() const { return world_->cols(); }
  int step() const { return step_; }
  bool done() const { return done_; }
  bool success() const { return metrics_.success; }
  bool truncated() const { return metrics_.truncated; }
  // Terminal for bootstrapping: success or every UAV failed (truncation is not terminal).
  bool terminal() const { return done_ && !metrics_.truncated; }
  float endurance_left() const {
    return 1.0f - static_cast<float>(step_) / static_cast<float>(world_->max_steps());
  }

  Pos pos(int uav) const { return fleet_.pos[static_cast<size_t>(uav)]; }
  bool alive(int uav) const { return fleet_.alive[static_cast<size_t>(uav)] != 0; }
  // Grounded for this episode by fleet.fly_min: never alive, not in the fleet that flies.
  bool grounded(int uav) const { return faults_.Grounded(uav); }
  int num_alive() const;
  bool connected(int uav) const { return links_.connected(uav); }
  // Whether UAV i receives what UAV j sends this step (both linked to the UGV, or peers).
  bool Hears(int i, int j) const { return links_.Hears(i, j); }
  // Whether the UGV receives UAV j this step (directly or through peers linked to it).
  bool UgvHears(int j) const { return links_.UgvHears(j); }

  // CDM of UAV i: its own observations merged with what it heard (cells are Cell values).
  const uint8_t* cdm(int uav) const { return maps_.cdm(uav); }
  // What UAV i gathered itself, never merged (the MADQN observation).
  const uint8_t* self_cdm(int uav) const { return maps_.self_cdm(uav); }
  // A number for the contents of cdm(uav), or -1 (SharedKnowledge::map_id).
  int64_t map_id(int uav) const { return maps_.map_id(uav); }
  // The UGV's merged CDM (the global state's map).
  const uint8_t* ugv_cdm() const { return maps_.ugv_cdm(); }
  // Where UAV i believes UAV j is (kNoPos if j failed); i's own entry is its true position.
  Pos KnownPos(int i, int j) const { return maps_.known_pos(i, j); }
  // Where the UGV believes UAV j is.
  Pos UgvKnownPos(int j) const { return maps_.ugv_pos(j); }
  Pos ugv_cell() const { return links_.ugv_cell(); }

  // Ground truth.
  const GridMap& truth() const { return layout_.truth(); }
  bool Covered(Pos p) const { return coverage_.covered(truth().Index(p)); }
  int covered_count() const { return coverage_.count(); }
  const std::vector<Pos>& starts() const { return layout_.starts(); }
  // Cells that need coverage (free and reachable from a start).
  bool NeedsCover(int index) const { return coverage_.needs_cover(index); }

  const UavStep& last_step(int uav) const { return fleet_.last[static_cast<size_t>(uav)]; }
  // Steps since UAV i last entered a cell its CDM did not show covered (0 at the start; a
  // blocked move counts as a step without one): what the UAV knows of its own progress, the
  // window observation's idle input (observation.h).
  int idle_steps(int uav) const { return fleet_.idle[static_cast<size_t>(uav)]; }
  const EpisodeMetrics& metrics() const { return metrics_; }
  // The coverage lower bound of this episode's layout, which the layers above compute
  // (planners::CoverageLowerBound): the rollouts record it once the episode has ended
  // (planners::RecordLowerBound). It is the only metric Env does not fill itself.
  void RecordLowerBound(int lb_steps, double lb_s, double lb_gap) {
    metrics_.lb_steps = lb_steps;
    metrics_.lb_s = lb_s;
    metrics_.lb_gap = lb_gap;
  }
  // Write access to every metric, for tests that set fields directly; the rollouts use
  // RecordLowerBound.
  EpisodeMetrics& mutable_metrics() { return metrics_; }

  // Comm-loss schedule of this episode (scripted and drawn), for tests and traces.
  bool InLossWindow(int uav, int step) const { return faults_.InLossWindow(uav, step); }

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
  bool Predicted(int uav, int cell) const { return prediction_.Predicted(uav, cell); }
  Pos PredictedPos(int uav) const { return prediction_.pos(uav); }
  // The UGV's belief of UAV j's position: its prediction if any, else the last one heard.
  Pos UgvBelievedPos(int j) const {
    const Pos p = prediction_.pos(j);
    return p.Valid() ? p : maps_.ugv_pos(j);
  }
  // What the UGV broadcast at the last exchange: ugv_cdm() plus the predicted cells.
  const uint8_t* ugv_broadcast_cdm() const { return prediction_.broadcast_cdm(maps_.ugv_cdm()); }
  // Whether cell `cell` of UAV i's CDM reads covered only because of a broadcast prediction.
  bool FromPrediction(int uav, int cell) const { return prediction_.FromPrediction(uav, cell); }

  // ---- mid-mission starts (training; DESIGN.md §4 "Mid-mission starts") ----
  // Before the first move, marks the cells at `cells` (indices) covered as an earlier part of
  // the mission would have left them: covered on the ground truth and, with the obstacles
  // within sense_radius of each, in the CDM of every flying UAV and the UGV (what the fleet
  // shared), but not in the UAVs' own maps. Later entries into them count as overlap. Ends
  // the episode if nothing is left to cover. Throws InputError after the first Choose or
  // Step, or for a cell off the grid or one that does not need coverage.
  void PreCover(std::span<const int> cells);

  // ---- leaving the mission (fault/: a UAV lost too long flies back to the UGV) ----
  // UAV `uav`, standing on the UGV's cell, hands its CDM over to the UGV and leaves the
  // mission: it no longer acts and leaves every view, like a failed UAV, but is not counted
  // as failed. Called between steps; it ends the episode when no UAV is left (the step
  // before keeps its rewards). Throws InputError when it is not alive or not AtUgv.
  void Retire(int uav);
  bool retired(int uav) const { return fleet_.retired[static_cast<size_t>(uav)] != 0; }
  // Whether a UAV at `p` is at the UGV: on its cell, or next to it when that cell is blocked.
  bool AtUgv(Pos p) const;

 private:
  // The fleet's physical state: where each UAV is, whether it is in the mission, whether it
  // left by returning to the UGV, what happened to it in the last step and its idle steps.
  struct FleetState {
    std::vector<Pos> pos;
    std::vector<uint8_t> alive;
    std::vector<uint8_t> retired;
    std::vector<UavStep> last;
    std::vector<int> idle;
  };

  void CheckCanChoose(int uav) const;  // InputError unless UAV `uav` may choose now
  void Sense(int uav);
  void ExchangeAndFail();
  bool ApplyFailures();  // true when a UAV failed
  void FinishEpisodeIfDone();

  std::shared_ptr<const World> world_;
  int n_ = 0;
  int step_ = 0;
  bool done_ = false;
  FleetState fleet_;
  EpisodeLayout layout_;
  Coverage coverage_;
  JointMove moves_;
  RadioLinks links_;
  SharedKnowledge maps_;
  PredictionLayer prediction_;
  FaultSchedule faults_;
  EpisodeEnd end_;
  EpisodeMetrics metrics_;
};

}  // namespace sert::world
