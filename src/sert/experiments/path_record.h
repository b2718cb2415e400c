// The path of one episode for the path pictures of paper Fig. 5, 6 and 15-17: the grid, its
// obstacles (the ground truth of the episode), the UGV's cell, and for every UAV its start
// and its cell after every step with the link state and the step it failed, as JSON that
// scripts/plot_experiment.py draws (solid where connected, dashed during comm loss, a cross
// at a failure, a circle at the start and a square at the end).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sert/planners/rollout.h"
#include "sert/world/env.h"

namespace sert::experiments {

class PathRecorder : public planners::TraceSink {
 public:
  // Call after env.Reset (RunEpisode does it before the first step, so the recorder takes
  // the episode's layout at its first OnStep unless Begin was called).
  void Begin(const world::Env& env);
  void OnStep(const world::Env& env) override;
  // {"rows", "cols", "cell_m", "dt_s", "obstacles": [[r, c]...], "ugv": [r, c],
  //  "uavs": [{"start": [r, c], "cells": [[r, c]...], "connected": [0|1...],
  //            "failed_step": k or -1}], "metrics": {...}} — cells[0] is the start;
  //  connected[k] is the link when the UAV decided its move out of cells[k] (the env's
  //  link state at that step), so the move cells[k] -> cells[k+1] flew lost when it is 0.
  nlohmann::json ToJson() const;
  // Adds the episode's scalar metrics to the JSON (after the episode).
  void SetMetrics(const world::EpisodeMetrics& m) { metrics_ = m; }

 private:
  struct Track {
    std::vector<std::array<int, 2>> cells;
    std::vector<int> connected;
    int failed_step = -1;
  };
  bool begun_ = false;
  int rows_ = 0;
  int cols_ = 0;
  double cell_m_ = 0;
  double dt_s_ = 0;
  std::vector<std::array<int, 2>> obstacles_;
  std::array<int, 2> ugv_{};
  std::vector<Track> tracks_;
  world::EpisodeMetrics metrics_;
};

}  // namespace sert::experiments
