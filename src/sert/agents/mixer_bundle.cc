// Mixers with targets and optimisers (see mixer_bundle.h).
#include "sert/agents/mixer_bundle.h"

#include "sert/core/error.h"
#include "sert/world/observation.h"

namespace sert::agents {

nn::SertMixerOptions SertOptions(const LearnerConfig& cfg) {
  nn::SertMixerOptions o;
  o.hidden = cfg.mixer_hidden;
  if (cfg.mixer_per_uav) {
    o.per_agent_offset = world::SummaryUavOffset(cfg.State());
    o.per_agent_width = world::kSummaryUavWidth;
  }
  return o;
}

MixerBundle MakeMixerBundle(Algo algo, const LearnerConfig& cfg, int uavs, int state_size,
                            int max_batch, uint64_t seed) {
  MixerBundle m;
  if (algo == Algo::kSert) {
    const nn::SertMixerOptions o = SertOptions(cfg);
    auto online =
        std::make_unique<nn::SertMixer>(*m.store, "mixer", uavs, state_size, max_batch, seed, o);
    auto target = std::make_unique<nn::SertMixer>(*m.target_store, "mixer", uavs, state_size,
                                                  max_batch, seed, o);
    nn::AdamOptions ao;
    ao.lr = static_cast<float>(cfg.mixer_hidden_lr);
    ao.group_lr = online->GroupLearningRates(static_cast<float>(cfg.mixer_hidden_lr),
                                             static_cast<float>(cfg.mixer_output_lr));
    ao.max_grad_norm = static_cast<float>(cfg.grad_clip);
    m.adam = std::make_unique<nn::Adam>(*m.store, ao);
    m.online = std::move(online);
    m.target = std::move(target);
  } else if (algo == Algo::kQmix) {
    m.online = std::make_unique<nn::QmixMixer>(*m.store, "mixer", uavs, state_size, max_batch, seed,
                                               cfg.qmix_embed);
    m.target = std::make_unique<nn::QmixMixer>(*m.target_store, "mixer", uavs, state_size,
                                               max_batch, seed, cfg.qmix_embed);
    nn::AdamOptions ao;
    ao.lr = static_cast<float>(cfg.qmix_lr);
    ao.max_grad_norm = static_cast<float>(cfg.grad_clip);
    m.adam = std::make_unique<nn::Adam>(*m.store, ao);
  } else if (algo == Algo::kVdn) {
    m.online = std::make_unique<nn::VdnMixer>(uavs, state_size, max_batch);
    m.target = std::make_unique<nn::VdnMixer>(uavs, state_size, max_batch);
  } else {
    SERT_CHECK(false);  // MADQN has no mixer
  }
  if (m.store->Size() > 0) nn::HardUpdate(*m.store, *m.target_store);
  return m;
}

}  // namespace sert::agents
