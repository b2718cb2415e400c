// The averaged policy of learner.policy_average (see policy_average.h).
#include "sert/agents/policy_average.h"

#include "sert/core/error.h"
#include "sert/nn/param_io.h"

namespace sert::agents {

PolicyAverage::PolicyAverage(const PrimaryNetworks& nets, const MixerBundle* mixer) {
  for (int k = 0; k < nets.count(); ++k) {
    nets_.push_back(std::make_unique<nn::ParamStore>());
    nn::CloneStore(*nets.net(k).online_store, *nets_.back());
  }
  if (mixer != nullptr && mixer->has_params()) {
    mixer_ = std::make_unique<nn::ParamStore>();
    nn::CloneStore(*mixer->store, *mixer_);
  }
}

void PolicyAverage::Update(const PrimaryNetworks& nets, const MixerBundle* mixer, float rate) {
  for (int k = 0; k < nets.count(); ++k)
    nn::SoftUpdate(*nets.net(k).online_store, *nets_[static_cast<size_t>(k)], rate);
  if (mixer_) nn::SoftUpdate(*mixer->store, *mixer_, rate);
}

void PolicyAverage::Sync(const PrimaryNetworks& nets, const MixerBundle* mixer) {
  Update(nets, mixer, 1.0f);
}

void PolicyAverage::Append(const PrimaryNetworks& nets, SafetensorsFile& file) const {
  for (int k = 0; k < nets.count(); ++k)
    nn::AppendParams(net(k), false, nets.Prefix(k) + "average.", file);
  if (mixer_) nn::AppendParams(*mixer_, false, "mixer.average.", file);
}

void PolicyAverage::Load(const SafetensorsFile& file, const PrimaryNetworks& nets,
                         const std::string& path) {
  const auto check = [&](const std::string& prefix, const nn::ParamStore& store) {
    const std::string first = prefix + store.Tensors().front().name;
    if (file.tensors.find(first) == file.tensors.end()) {
      ThrowInput(
          "{}: the checkpoint has no averaged policy ('{}' is missing), and this run's "
          "learner.policy_average needs one",
          path, first);
    }
  };
  for (int k = 0; k < nets.count(); ++k) {
    const std::string prefix = nets.Prefix(k) + "average.";
    check(prefix, net(k));
    nn::CopyParams(file, prefix, path, *nets_[static_cast<size_t>(k)]);
  }
  if (mixer_) {
    check("mixer.average.", *mixer_);
    nn::CopyParams(file, "mixer.average.", path, *mixer_);
  }
}

}  // namespace sert::agents
