// A trained run's greedy policy for Python: sert.load_run's engine. Reads
// RUN_DIR/config.toml and model.safetensors (checksums and finiteness checked as `sert eval`
// checks them, train/checkpoint_check.h), rebuilds each primary Q-network (agents/
// primary_networks.h: a shared network's input is the observation followed by the UAV's
// one-hot over agents::kSharedNetworkSlots slots) with the nn/ layers the learner runs, and
// evaluates them on observation vectors. So Act on the observation `sert eval` encodes, with its
// action mask, returns its move bit for bit (fault/fault_tolerant_policy.h, stale execution: argmax
// over the mask, the first best on ties).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core_env.h"
#include "sert/core/safetensors.h"
#include "sert/nn/mlp.h"
#include "sert/nn/params.h"
#include "sert/train/run_config.h"

namespace sert::py {

class RunPolicy {
 public:
  // `fleet` picks a bank's member (0: its largest fleet); an ordinary run ignores it unless
  // it differs from the run's fleet.
  RunPolicy(const std::string& run_dir, int fleet);

  const std::string& run_dir() const { return run_dir_; }
  const train::RunConfig& config() const { return cfg_; }
  const SafetensorsFile& model() const { return model_; }
  const ObsOptions& obs() const { return obs_; }
  bool shared() const { return shared_; }
  bool safe_moves() const { return cfg_.learner.safe_moves; }
  int num_uavs() const { return cfg_.scenario.fleet.uavs; }
  int obs_size() const { return obs_size_; }

  // Q(obs, ·) of UAV slot `uav` (obs_size() floats).
  std::array<float, 4> QValues(const float* obs, int uav);
  // argmax over the moves of `mask` (bit m = move m; 0 means every move).
  int Act(const float* obs, int uav, uint8_t mask);

 private:
  struct Net {
    std::unique_ptr<nn::ParamStore> store;
    std::unique_ptr<nn::Mlp> mlp;
  };
  std::string run_dir_;
  train::RunConfig cfg_;
  SafetensorsFile model_;
  ObsOptions obs_;
  bool shared_ = false;
  bool uav_id_ = false;  // the shared network's input holds the UAV one-hot
  int obs_size_ = 0;
  int input_size_ = 0;
  std::vector<Net> nets_;
  nn::Matrix x_;
};

}  // namespace sert::py
