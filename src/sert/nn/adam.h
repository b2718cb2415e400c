// Adam (Kingma & Ba 2015) exactly as torch.optim.Adam with its defaults (DESIGN.md §4):
// β1 = 0.9, β2 = 0.999, ε = 1e-8, bias correction, no weight decay, no AMSGrad:
//
//   m ← β1·m + (1 − β1)·g          v ← β2·v + (1 − β2)·g²
//   p ← p − lr/(1 − β1^t) · m / (√v / √(1 − β2^t) + ε)
//
// over the flat buffers of a ParamStore, with one learning rate per parameter group (the SERT
// hypernetwork trains its hidden layers at 3e-4 and its output layer at 8e-4, paper Table 1)
// and `lr` for parameters outside every named group. Optional clipping rescales the gradient
// to a global L2 norm of at most max_grad_norm, as torch.nn.utils.clip_grad_norm_ (off when
// max_grad_norm ≤ 0). Step() allocates nothing.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sert/nn/params.h"

namespace sert::nn {

struct AdamOptions {
  float lr = 1e-3f;  // learning rate outside the groups named in group_lr
  // The decays are double, as PyTorch's Python floats: 1 − β computed from a float β2 would
  // be 1.3e-5 off 0.001 and shift every step by about 6e-6 relative.
  double beta1 = 0.9;                          // decay of the first moment
  double beta2 = 0.999;                        // decay of the second moment
  float eps = 1e-8f;                           // added to √v̂
  std::map<std::string, float> group_lr = {};  // group name → learning rate
  float max_grad_norm = 0.0f;                  // global-norm clipping; ≤ 0: off
};

class Adam {
 public:
  // Throws InputError for values out of range and for a group name the store lacks.
  Adam(ParamStore& store, AdamOptions options);

  // One update from the store's gradients (clipped first when enabled).
  void Step();

  void SetLearningRate(float lr);
  void SetGroupLearningRate(const std::string& group, float lr);

  int64_t StepCount() const { return step_; }
  // Global gradient norm before clipping at the last Step (0 when clipping is off).
  float LastGradNorm() const { return last_grad_norm_; }
  const AdamOptions& Options() const { return options_; }

  // Moments, for checkpoints.
  const Vector& FirstMoment() const { return m_; }
  const Vector& SecondMoment() const { return v_; }
  void SetState(int64_t step, const Vector& m, const Vector& v);

 private:
  struct Segment {
    size_t begin;
    size_t end;
    float lr;
  };
  void BuildSegments();

  ParamStore* store_;
  AdamOptions options_;
  std::vector<Segment> segments_;  // cover [0, store size) in order
  Vector m_;
  Vector v_;
  int64_t step_ = 0;
  float last_grad_norm_ = 0.0f;
};

}  // namespace sert::nn
