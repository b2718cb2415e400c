// One Q-network with its target and optimiser (paper §4.1.3-4.1.4, Table 1): the online
// MLP, a target MLP of the same layout, Adam over the online parameters, and the soft target
// update. Used for each UAV's primary network; the mixers have their own bundle in
// multi_agent_dqn.cc. The ParamStores live on the heap so the networks' views stay valid.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sert/nn/adam.h"
#include "sert/nn/mlp.h"
#include "sert/nn/params.h"

namespace sert::agents {

struct QNetwork {
  // sizes = {in, hidden..., 4}; `max_batch` bounds online and target batches separately.
  // `options` (the move prior) apply to both.
  QNetwork(const std::string& name, std::vector<int> sizes, int online_max_batch,
           int target_max_batch, uint64_t seed, float lr, float grad_clip,
           nn::MlpOptions options = {})
      : online_store(std::make_unique<nn::ParamStore>()),
        target_store(std::make_unique<nn::ParamStore>()),
        online(*online_store, name, sizes, online_max_batch, seed, options),
        target(*target_store, name, sizes, target_max_batch, seed, options),
        adam(*online_store, MakeAdamOptions(lr, grad_clip)) {
    nn::HardUpdate(*online_store, *target_store);
  }

  static nn::AdamOptions MakeAdamOptions(float lr, float grad_clip) {
    nn::AdamOptions o;
    o.lr = lr;
    o.max_grad_norm = grad_clip;
    return o;
  }

  std::unique_ptr<nn::ParamStore> online_store;
  std::unique_ptr<nn::ParamStore> target_store;
  nn::Mlp online;
  nn::Mlp target;
  nn::Adam adam;
};

}  // namespace sert::agents
