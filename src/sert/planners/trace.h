// The per-step trace of a rollout (DESIGN.md §1 runner; `--trace` of sert simulate and sert
// eval): the TraceSink interface every recorder implements, and CsvTrace, the CSV file the
// command line writes and `sert view` (viz/) draws.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sert/world/env.h"

namespace sert::planners {

// Receives every step of a rollout.
class TraceSink {
 public:
  virtual ~TraceSink() = default;
  // The episode index written with the following steps (set by RunEpisodes).
  void set_episode(int episode) { episode_ = episode; }
  int episode() const { return episode_; }
  // Called after each env.Step(); env.step() - 1 is the index of the step just taken.
  virtual void OnStep(const world::Env& env) = 0;
  // Called when UAV `uav` docked with the UGV and left the mission (Env::Retire) right after
  // the step last passed to OnStep (fault/fault_runner.h's return rule).
  virtual void OnReturn(const world::Env& /*env*/, int /*uav*/) {}

 private:
  int episode_ = 0;
};

// CSV trace, one row per UAV that acted in a step:
//   episode,step,uav,row,col,action,blocked,reward,connected,covered,
//   alive,returned,overlap,heard,pred_row,pred_col,predicted,reverted,known,layout
// row/col are the position after the step, `covered` the covered cells so far (after the
// step), `step` the 0-based index of the step (as in a plan file), so the step, uav and
// action columns replay as a plan. The later columns:
//   alive     0 when the UAV failed at the end of this step (after its move)
//   returned  1 when it docked with the UGV after this step and left the mission
//   overlap   1 when its move entered a cell already covered
//   heard     1 when the UGV hears it (directly or through peers) after the step
//   pred_row, pred_col  where the UGV predicts it is (-1 -1: no prediction)
//   predicted cells newly in the UGV's prediction layer for this UAV (`r:c;r:c`)
//   reverted  cells dropped from that layer that nobody covered: they read uncovered again
//   known     (first row of a step) obstacle cells the UGV's map holds newly after the step
//   layout    (first row of an episode) `rows=R cols=C dt=S cell=M cover=K ugv=r:c
//             starts=r:c;... obstacles=r:c;...`: the grid, time step, cell size, cells to
//             cover, the UGV's cell, the starts and the episode's true obstacles.
class CsvTrace : public TraceSink {
 public:
  CsvTrace();
  void OnStep(const world::Env& env) override;
  void OnReturn(const world::Env& env, int uav) override;
  const std::string& text() const { return text_; }

 private:
  void BeginEpisode(const world::Env& env);
  std::string text_;
  // Where this step's `returned` digit of each UAV lies in text_ (npos: no row).
  std::vector<size_t> returned_at_;
  // The prediction layers and the UGV's obstacles as last written (diffed each step).
  std::vector<uint8_t> pred_seen_;
  std::vector<uint8_t> known_seen_;
};

}  // namespace sert::planners
