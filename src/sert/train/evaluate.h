// Evaluation of a trained run (DESIGN.md §1 `train`): rolls out the greedy learned policy
// on fresh seeded episodes through the same runner as the planners (planners::RunEpisode),
// so `sert eval` and `sert simulate` write the same columns and compare directly.
#pragma once

#include <memory>
#include <string>

#include "sert/agents/learner.h"
#include "sert/train/run_config.h"
#include "sert/world/policy.h"

namespace sert::train {

// The greedy policy of a learner: argmax over legal moves of Q_i(s_i, ·).
class LearnedPolicy : public world::Policy {
 public:
  LearnedPolicy(std::shared_ptr<agents::Learner> learner, std::string name);
  std::string Name() const override { return name_; }
  world::Move Act(const world::Env& env, int uav) override;

 private:
  std::shared_ptr<agents::Learner> learner_;
  std::string name_;
  Rng unused_rng_;
};

// Loads RUN_DIR/model.safetensors into a learner built from RUN_DIR/config.toml for `world`
// (the evaluation scenario may differ from the training one, e.g. fewer UAVs or faults, as
// long as the networks' shapes match). Throws InputError naming the file on any mismatch.
std::shared_ptr<agents::Learner> LoadTrainedLearner(const std::string& run_dir,
                                                    const RunConfig& run_cfg,
                                                    const world::World& world);

}  // namespace sert::train
