// Mixers: the joint value Q_tot(S, q_1..q_N) from per-agent values and the global state
// (DESIGN.md §4; PyMARL's `mixer.forward(agent_qs, states)`):
//
//   Forward(qs [N, B], state [S, B]) → Q_tot [1, B]
//   Backward(dQ_tot [1, B]) → dqs [N, B], and accumulates the mixer's own parameter gradients
//
// SertMixer (paper §4.1.1): a hypernetwork S → 256 → 256 → N with ReLU on every layer, the
//   output included, gives weights w(S) ≥ 0, and Q_tot = Σ_i w_i(S)·q_i. Monotonic and linear
//   in the qs, so the joint max of a target is exact: Σ_i w_i max_a Q_i (DESIGN.md §4).
//   Parameter groups "<name>.hidden" (the two hidden layers, Adam lr 3e-4) and
//   "<name>.output" (the output layer, the paper's "mixture network", lr 8e-4).
//   Per-UAV weights (SertMixerOptions::per_agent_width P > 0): the state is laid out as
//   [head | N slots of P values | tail], and one hypernetwork (head, slot_i, tail) → w_i,
//   applied to every UAV, gives the weights, so its parameters do not depend on N and one
//   mixer fits any fleet (the summary state of world/observation.h has this layout).
// QmixMixer (Rashid et al. 2018, PyMARL's QMixer with hypernet_layers = 1, embed E = 32):
//   w1 = |Linear(S → N·E)|, b1 = Linear(S → E), h = ELU(qsᵀ·w1 + b1),
//   w_final = |Linear(S → E)|, V = Linear(ReLU(Linear(S → E)) → 1), Q_tot = h·w_final + V.
//   w1 of a sample is the row-major [N, E] view of its N·E outputs (PyTorch's .view).
// VdnMixer (Sunehag et al. 2018): Q_tot = Σ_i q_i, no parameters.
//
// Inputs follow dense.h: state must stay alive and unchanged until Backward; qs is copied.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "sert/nn/dense.h"
#include "sert/nn/mlp.h"

namespace sert::nn {

class Mixer {
 public:
  virtual ~Mixer() = default;

  virtual ConstMatrixMap Forward(const ConstMatrixRef& qs, const ConstMatrixRef& state) = 0;
  virtual ConstMatrixMap Backward(const ConstMatrixRef& d_qtot) = 0;

  virtual int NumAgents() const = 0;
  virtual int StateSize() const = 0;
};

struct SertMixerOptions {
  int hidden = 256;                               // width of the two hidden layers (paper Table 1)
  SparseInput sparse_input = SparseInput::kAuto;  // the state is 0/1 planes too
  int per_agent_offset = 0;                       // size of the head before the per-UAV slots
  int per_agent_width = 0;  // P: values per UAV slot; 0 = one network over the whole state
};

class SertMixer final : public Mixer {
 public:
  static constexpr float kDefaultHiddenLr = 3e-4f;
  static constexpr float kDefaultOutputLr = 8e-4f;

  SertMixer(ParamStore& store, const std::string& name, int num_agents, int state_size,
            int max_batch, uint64_t seed, SertMixerOptions options = {});

  ConstMatrixMap Forward(const ConstMatrixRef& qs, const ConstMatrixRef& state) override;
  ConstMatrixMap Backward(const ConstMatrixRef& d_qtot) override;

  // The hypernetwork alone: w(S) [N, B]; Weights() then returns it. For targets, where only
  // Σ_i w_i max_a Q_i is needed.
  ConstMatrixMap ComputeWeights(const ConstMatrixRef& state);
  ConstMatrixMap Weights() const;  // [N, B] of the last forward

  int NumAgents() const override { return num_agents_; }
  int StateSize() const override { return state_size_; }
  bool PerAgent() const { return per_width_ > 0; }
  const std::string& HiddenGroup() const { return hidden_group_; }
  const std::string& OutputGroup() const { return output_group_; }
  // {hidden group: hidden_lr, output group: output_lr} for AdamOptions::group_lr.
  std::map<std::string, float> GroupLearningRates(float hidden_lr = kDefaultHiddenLr,
                                                  float output_lr = kDefaultOutputLr) const;
  const Mlp& Hypernet() const { return hyper_; }

 private:
  int num_agents_;
  int state_size_;
  int per_offset_;
  int per_width_;
  Mlp hyper_;
  std::string hidden_group_;
  std::string output_group_;
  Matrix x_;     // per-UAV inputs [head + P + tail, N·max_batch], column b·N + i (per-agent only)
  Matrix qs_;    // [N, max_batch] copy of the last qs
  Matrix qtot_;  // [1, max_batch]
  Matrix dw_;    // [N, max_batch]
  Matrix dqs_;   // [N, max_batch]
};

class QmixMixer final : public Mixer {
 public:
  QmixMixer(ParamStore& store, const std::string& name, int num_agents, int state_size,
            int max_batch, uint64_t seed, int embed = 32);

  ConstMatrixMap Forward(const ConstMatrixRef& qs, const ConstMatrixRef& state) override;
  ConstMatrixMap Backward(const ConstMatrixRef& d_qtot) override;

  int NumAgents() const override { return num_agents_; }
  int StateSize() const override { return state_size_; }
  int Embed() const { return embed_; }
  // |hyper_w_1(S)| [N·E, B] (row i·E + e is w1(i, e)) and |hyper_w_final(S)| [E, B].
  ConstMatrixMap W1() const { return {w1_.data(), Eigen::Index{num_agents_} * embed_, batch_}; }
  ConstMatrixMap WFinal() const { return {w_final_.data(), embed_, batch_}; }

 private:
  int num_agents_;
  int state_size_;
  int embed_;
  int batch_ = 0;
  Rng init_rng_;     // draws the layers' initial values in order, like one torch generator
  Dense hyper_w1_;   // S → N·E
  Dense hyper_b1_;   // S → E
  Dense hyper_wf_;   // S → E
  Dense v_hidden_;   // S → E, ReLU
  Dense v_out_;      // E → 1
  Matrix qs_;        // [N, max_batch]
  Matrix w1_;        // [N·E, max_batch]
  Matrix w_final_;   // [E, max_batch]
  Matrix hidden_;    // [E, max_batch] ELU output
  Matrix qtot_;      // [1, max_batch]
  Matrix d_hidden_;  // [E, max_batch] gradient w.r.t. the ELU's input
  Matrix d_w1_;      // [N·E, max_batch]
  Matrix d_wf_;      // [E, max_batch]
  Matrix dqs_;       // [N, max_batch]
};

class VdnMixer final : public Mixer {
 public:
  VdnMixer(int num_agents, int state_size, int max_batch);

  ConstMatrixMap Forward(const ConstMatrixRef& qs, const ConstMatrixRef& state) override;
  ConstMatrixMap Backward(const ConstMatrixRef& d_qtot) override;

  int NumAgents() const override { return num_agents_; }
  int StateSize() const override { return state_size_; }

 private:
  int num_agents_;
  int state_size_;
  int batch_ = 0;
  Matrix qtot_;  // [1, max_batch]
  Matrix dqs_;   // [N, max_batch]
};

enum class MixerKind { kSert, kQmix, kVdn };

// The mixer a learner config names (DESIGN.md §4: one learner, mixers chosen by config).
std::unique_ptr<Mixer> MakeMixer(MixerKind kind, ParamStore& store, const std::string& name,
                                 int num_agents, int state_size, int max_batch, uint64_t seed);

}  // namespace sert::nn
