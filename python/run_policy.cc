// A trained run's greedy policy for Python (see run_policy.h).
#include "run_policy.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "sert/agents/primary_networks.h"
#include "sert/core/error.h"
#include "sert/nn/param_io.h"
#include "sert/train/checkpoint_check.h"
#include "sert/train/policy_bank_run.h"
#include "sert/train/trainer.h"
#include "sert/world/types.h"

namespace sert::py {

namespace fs = std::filesystem;

RunPolicy::RunPolicy(const std::string& run_dir, int fleet) {
  std::string member = run_dir;
  if (train::IsBankRun(run_dir)) {
    const auto sizes = train::BankFleetSizes(run_dir);
    member = train::RunForFleet(run_dir,
                                fleet > 0 ? fleet : *std::max_element(sizes.begin(), sizes.end()));
  }
  run_dir_ = member;
  cfg_ = train::ReadRunConfig(member);
  if (fleet > 0 && fleet != cfg_.scenario.fleet.uavs) {
    ThrowInput("run '{}' was trained for {} UAVs, not fleet = {}", run_dir,
               cfg_.scenario.fleet.uavs, fleet);
  }
  const std::string path = (fs::path(member) / "model.safetensors").string();
  if (!fs::exists(path)) {
    ThrowInput("run '{}' has no trained model ({} is missing; is training finished?)", member,
               path);
  }
  model_ = ReadSafetensors(path);
  train::CheckModel(model_, path);
  obs_.spec = cfg_.learner.Frame();
  obs_.kind = agents::ParseChoices(cfg_.learner).algo == agents::Algo::kMadqn
                  ? world::ObsKind::kLocalOnly
                  : world::ObsKind::kLocal;
  shared_ = cfg_.learner.shared_network;
  const int count = shared_ ? 1 : num_uavs();
  for (int k = 0; k < count; ++k) {
    const std::string name = shared_ ? std::string("shared") : fmt::format("uav{}", k);
    const std::string first = fmt::format("{}.{}.0.weight", name, name);
    const auto it = model_.tensors.find(first);
    if (it == model_.tensors.end() || it->second.shape.size() != 2) {
      ThrowInput("{}: no primary network '{}' (tensor {} [out, in] missing)", path, name, first);
    }
    const int in = static_cast<int>(it->second.shape[1]);
    std::vector<int> sizes = {in};
    sizes.insert(sizes.end(), cfg_.learner.hidden.begin(), cfg_.learner.hidden.end());
    sizes.push_back(world::kNumMoves);
    Net net;
    net.store = std::make_unique<nn::ParamStore>();
    net.mlp = std::make_unique<nn::Mlp>(*net.store, name, sizes, 1, 0,
                                        agents::MovePriorOptions(cfg_.learner));
    nn::CopyParams(model_, name + ".", path, *net.store);
    nets_.push_back(std::move(net));
    input_size_ = in;
  }
  // A shared network takes the UAV one-hot after the observation unless trained without it.
  uav_id_ = shared_ && cfg_.learner.uav_id_input;
  obs_size_ = input_size_ - (uav_id_ ? agents::kSharedNetworkSlots : 0);
  x_.resize(input_size_, 1);
}

std::array<float, 4> RunPolicy::QValues(const float* obs, int uav) {
  if (uav < 0 || uav >= num_uavs()) {
    ThrowInput("uav {}: the run's fleet has UAVs 0..{}", uav, num_uavs() - 1);
  }
  std::copy(obs, obs + obs_size_, x_.data());
  if (uav_id_) {
    std::fill(x_.data() + obs_size_, x_.data() + input_size_, 0.0f);
    x_(obs_size_ + uav, 0) = 1.0f;
  }
  const auto out = nets_[shared_ ? 0 : static_cast<size_t>(uav)].mlp->Forward(x_);
  std::array<float, 4> q{};
  for (int a = 0; a < world::kNumMoves; ++a) q[static_cast<size_t>(a)] = out(a, 0);
  return q;
}

int RunPolicy::Act(const float* obs, int uav, uint8_t mask) {
  const std::array<float, 4> q = QValues(obs, uav);
  if ((mask & 0xF) == 0) mask = 0xF;
  int best = -1;
  for (int a = 0; a < world::kNumMoves; ++a) {
    if ((mask >> a & 1) == 0) continue;
    if (best < 0 || q[static_cast<size_t>(a)] > q[static_cast<size_t>(best)]) best = a;
  }
  return best;
}

}  // namespace sert::py
