// See evaluate.h.
#include "sert/train/evaluate.h"

#include <filesystem>

#include "sert/core/error.h"
#include "sert/core/safetensors.h"
#include "sert/agents/learner_io.h"
#include "sert/train/checkpoint_check.h"
#include "sert/train/memory_estimate.h"

namespace sert::train {

LearnedPolicy::LearnedPolicy(std::shared_ptr<agents::Learner> learner, std::string name)
    : learner_(std::move(learner)), name_(std::move(name)) {}

world::Move LearnedPolicy::Act(const world::Env& env, int uav) {
  return learner_->Act(env, uav, /*epsilon=*/0.0, unused_rng_);
}

std::shared_ptr<agents::Learner> LoadTrainedLearner(const std::string& run_dir,
                                                    const RunConfig& run_cfg,
                                                    const world::World& world) {
  const std::string model = (std::filesystem::path(run_dir) / "model.safetensors").string();
  if (!std::filesystem::exists(model)) {
    ThrowInput("run '{}' has no trained model ({} is missing; is training finished?)", run_dir,
               model);
  }
  // Checksums, finiteness (an all-NaN model would be "evaluated" as success 0) and the memory
  // the networks need, before the learner is built (train/checkpoint_check.h).
  const SafetensorsFile file = ReadSafetensors(model);
  CheckModel(file, model);
  // Where the mixer does not fit (another fleet, or another grid for a mixer over the grid's
  // planes) it would hold no trained weights (LoadModel leaves it out), so the learner is built
  // without it: on a large grid it would be most of the memory.
  const bool mixer_fits = agents::MixerFits(file, world.rows(), world.cols(), world.num_uavs());
  const agents::LearnerUse use = mixer_fits ? agents::LearnerUse::kTrain : agents::LearnerUse::kAct;
  CheckMemoryFits(run_cfg, world, /*with_replay=*/false, -1, /*with_mixer=*/mixer_fits);
  std::shared_ptr<agents::Learner> learner = agents::MakeLearner(
      run_cfg.learner, run_cfg.replay, world, static_cast<uint64_t>(run_cfg.train.seed), 1, use);
  learner->LoadModel(model);
  return learner;
}

}  // namespace sert::train
