// The learner family's model and checkpoint files (see learner_checkpoint.h).
#include "sert/agents/learner_checkpoint.h"

#include <fmt/format.h>

#include <limits>

#include "sert/core/error.h"
#include "sert/core/safetensors.h"
#include "sert/nn/param_io.h"

namespace sert::agents {

void SaveModelFile(const std::string& path, const std::map<std::string, std::string>& metadata,
                   const LearnerShape& shape, const PrimaryNetworks& nets, const MixerBundle* mixer,
                   const PolicyAverage* average) {
  SafetensorsFile file;
  file.metadata = metadata;
  AddShapeMetadata(shape, file);
  for (int k = 0; k < nets.count(); ++k) {
    const nn::ParamStore& store = average ? average->net(k) : *nets.net(k).online_store;
    nn::AppendParams(store, false, nets.Prefix(k), file);
  }
  if (mixer != nullptr && mixer->has_params()) {
    const nn::ParamStore& store = average ? *average->mixer() : *mixer->store;
    nn::AppendParams(store, false, "mixer.", file);
  }
  WriteSafetensors(path, file);
}

std::map<std::string, std::string> LoadModelFile(const std::string& path, const LearnerShape& shape,
                                                 PrimaryNetworks& nets, MixerBundle* mixer,
                                                 bool size_free_grid, bool* mixer_loaded) {
  const SafetensorsFile file = ReadSafetensors(path);
  const bool own_size = CheckModelFits(shape, file, path, size_free_grid);
  for (int k = 0; k < nets.count(); ++k)
    nn::CopyParams(file, nets.Prefix(k), path, *nets.net(k).online_store);
  nets.HardSyncTargets();
  const bool with_mixer = own_size && mixer != nullptr && mixer->has_params();
  if (with_mixer) {
    nn::CopyParams(file, "mixer.", path, *mixer->store);
    nn::HardUpdate(*mixer->store, *mixer->target_store);
  }
  if (mixer_loaded != nullptr) *mixer_loaded = own_size;
  return file.metadata;
}

bool InitFromFile(const std::string& path, const LearnerShape& shape, PrimaryNetworks& nets,
                  MixerBundle* mixer) {
  const SafetensorsFile file = ReadSafetensors(path);
  const auto it = file.metadata.find("shared_network");
  const bool shared = it != file.metadata.end() && it->second == "1";
  if (shared != nets.shared()) {
    ThrowInput("{}: its primary networks are {}, this learner's are {}", path,
               shared ? "one shared network" : "per UAV",
               nets.shared() ? "one shared network" : "per UAV");
  }
  for (int k = 0; k < nets.count(); ++k)
    nn::CopyParams(file, nets.Prefix(k), path, *nets.net(k).online_store);
  nets.HardSyncTargets();
  if (mixer == nullptr || !mixer->has_params()) return false;
  const auto algo = file.metadata.find("learner_algo");
  const bool same_state = MixerStateBlocks(file, path) == shape.state_blocks &&
                          MixerPerUav(file, path) == shape.mixer_per_uav;
  if (algo == file.metadata.end() || algo->second != shape.algo || !same_state ||
      !MixerFits(file, shape.rows, shape.cols, shape.uavs)) {
    return false;
  }
  // A mixer of another width (learner.mixer_hidden, qmix_embed) stays as initialised.
  for (const auto& t : mixer->store->Tensors()) {
    const auto found = file.tensors.find("mixer." + t.name);
    if (found == file.tensors.end() || found->second.shape != t.shape) return false;
  }
  nn::CopyParams(file, "mixer.", path, *mixer->store);
  nn::HardUpdate(*mixer->store, *mixer->target_store);
  return true;
}

void SaveStateFile(const std::string& path, const LearnerShape& shape, long long train_steps,
                   const PrimaryNetworks& nets, const MixerBundle* mixer,
                   const PolicyAverage* average, const BatchSampler& sampler) {
  SafetensorsFile file;
  AddShapeMetadata(shape, file);
  file.metadata["train_steps"] = std::to_string(train_steps);
  file.metadata["int_rng"] = RngString(sampler.joint_rng());
  for (int i = 0; i < shape.uavs; ++i)
    file.metadata[fmt::format("uav{}.rng", i)] = RngString(sampler.uav_rng(i));
  for (int k = 0; k < nets.count(); ++k) {
    const QNetwork& net = nets.net(k);
    const std::string p = nets.Prefix(k);
    nn::AppendParams(*net.online_store, false, p, file);
    nn::AppendParams(*net.target_store, false, p + "target.", file);
    AppendAdam(net.adam, p + "adam.", file);
  }
  if (mixer != nullptr && mixer->has_params()) {
    nn::AppendParams(*mixer->store, false, "mixer.", file);
    nn::AppendParams(*mixer->target_store, false, "mixer.target.", file);
    if (mixer->adam) AppendAdam(*mixer->adam, "mixer.adam.", file);
  }
  if (average) average->Append(nets, file);
  for (int k = 0; k < sampler.num_priority_sets(); ++k) {
    std::vector<float> abs_td;
    std::vector<int64_t> counters;
    sampler.priorities(k).Save(abs_td, counters);
    const std::string p = fmt::format("priorities{}.", k);
    file.tensors[p + "abs_td"] =
        SafetensorsTensor::FromF32({static_cast<int64_t>(abs_td.size())}, abs_td);
    file.metadata[p + "synced"] = std::to_string(counters[0]);
    file.metadata[p + "max_bits"] = std::to_string(counters[1]);
  }
  WriteSafetensors(path, file);
}

long long LoadStateFile(const std::string& path, const LearnerShape& shape, PrimaryNetworks& nets,
                        MixerBundle* mixer, PolicyAverage* average, BatchSampler& sampler,
                        bool keeps_priorities, std::vector<PendingPriorities>& pending) {
  const SafetensorsFile file = ReadSafetensors(path);
  CheckShapeMetadata(shape, file, path);
  const long long train_steps = MetaInt(file, "train_steps", path, 0, int64_t{1} << 62);
  sampler.joint_rng().SetState(ParseRng(Meta(file, "int_rng", path), path));
  for (int i = 0; i < shape.uavs; ++i) {
    sampler.uav_rng(i).SetState(ParseRng(Meta(file, fmt::format("uav{}.rng", i), path), path));
  }
  for (int k = 0; k < nets.count(); ++k) {
    QNetwork& net = nets.net(k);
    const std::string p = nets.Prefix(k);
    nn::CopyParams(file, p, path, *net.online_store);
    nn::CopyParams(file, p + "target.", path, *net.target_store);
    LoadAdam(file, p + "adam.", path, net.adam);
  }
  if (mixer != nullptr && mixer->has_params()) {
    nn::CopyParams(file, "mixer.", path, *mixer->store);
    nn::CopyParams(file, "mixer.target.", path, *mixer->target_store);
    if (mixer->adam) LoadAdam(file, "mixer.adam.", path, *mixer->adam);
  }
  if (average) average->Load(file, nets, path);
  pending.clear();
  if (keeps_priorities) {
    for (int k = 0; k < nets.count(); ++k) {
      const std::string p = fmt::format("priorities{}.", k);
      const auto it = file.tensors.find(p + "abs_td");
      if (it == file.tensors.end() || it->second.dtype != DType::kF32) {
        ThrowInput("{}: replay priorities '{}abs_td' are missing", path, p);
      }
      PendingPriorities pp;
      pp.abs_td = it->second.ToF32();
      pp.counters = {MetaInt(file, p + "synced", path, 0, int64_t{1} << 62),
                     MetaInt(file, p + "max_bits", path, std::numeric_limits<int32_t>::min(),
                             std::numeric_limits<int32_t>::max())};
      pp.source = path;
      pending.push_back(std::move(pp));
    }
  }
  return train_steps;
}

}  // namespace sert::agents
