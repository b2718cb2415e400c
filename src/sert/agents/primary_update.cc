// The primary network's update (see primary_update.h).
#include "sert/agents/primary_update.h"

#include <fmt/format.h>

#include <cmath>

#include "sert/core/error.h"

namespace sert::agents {

void UpdatePrimary(PrimaryNetworks& nets, int k, NetBatch& b, const replay::TransitionStore& store,
                   nn::TdLoss loss, const PrimaryTargets& t, long long step) {
  const int batch = static_cast<int>(b.samples.size());
  // States into x, n-step bootstrap states into xn and their legal moves into mask, one
  // column per sample (the sample's own UAV's view, whichever network evaluates it).
  for (int c = 0; c < batch; ++c) {
    const Sample& s = b.samples[static_cast<size_t>(c)];
    nets.EncodeStored(store, s.id.group, s.id.uav, b.x.col(c).data());
    nets.EncodeStored(store, s.nstep.boot, s.id.uav, b.xn.col(c).data());
    const uint8_t legal = nets.Mask(store, s.nstep.boot, s.id.uav);
    for (int a = 0; a < kActions; ++a) b.mask(a, c) = static_cast<uint8_t>(legal >> a & 1);
  }
  nets.BootstrapValues(k, b, batch, b.tmax);
  QNetwork& net = nets.net(k);
  const auto q = net.online.Forward(b.x.leftCols(batch));
  b.pred.resize(static_cast<size_t>(batch));
  b.target.resize(static_cast<size_t>(batch));
  b.grad.resize(static_cast<size_t>(batch));
  b.abs_td.resize(static_cast<size_t>(batch));
  b.actions.resize(static_cast<size_t>(batch));
  const float lam = t.lambda;
  for (int c = 0; c < batch; ++c) {
    const Sample& s = b.samples[static_cast<size_t>(c)];
    const float done = s.nstep.done ? 1.0f : 0.0f;
    float boot = b.tmax[static_cast<size_t>(c)];
    if (lam > 0) boot = lam * t.v_int[c] * t.v_scale + (1 - lam) * boot;
    b.target[static_cast<size_t>(c)] = s.nstep.ret + s.nstep.discount * (1 - done) * boot;
    const int action = store.Action(s.id.group, s.id.uav);
    b.actions[static_cast<size_t>(c)] = action;
    b.pred[static_cast<size_t>(c)] = q(action, c);
    b.abs_td[static_cast<size_t>(c)] =
        std::abs(b.target[static_cast<size_t>(c)] - b.pred[static_cast<size_t>(c)]);
  }
  if (t.weighted) {
    b.weights.resize(static_cast<size_t>(batch));
    for (int c = 0; c < batch; ++c)
      b.weights[static_cast<size_t>(c)] = b.samples[static_cast<size_t>(c)].weight;
    b.loss = nn::ComputeWeightedLoss(loss, b.pred, b.target, b.weights, b.grad);
  } else {
    b.loss = nn::ComputeLoss(loss, b.pred, b.target, b.grad);
  }
  CheckFinite(b.loss,
              nets.shared() ? std::string("shared primary network")
                            : fmt::format("primary network of UAV {}", k),
              step);
  nn::ScatterActions(b.grad, b.actions, b.dq);
  // DQfD's large-margin loss on the demonstrated samples, and on the learner's own
  // transitions that the demonstrating planner flew (learner.expert_mix) or labelled
  // (learner.expert_labels: the label is the planner's move, not the one flown).
  b.margin_loss = 0;
  if (t.margin_weight > 0) {
    const float scale = t.margin_weight / static_cast<float>(batch);
    double sum = 0;
    int demos = 0;
    for (int c = 0; c < batch; ++c) {
      const Sample& s = b.samples[static_cast<size_t>(c)];
      if (!s.demo && !store.Expert(s.id.group, s.id.uav)) continue;
      const int expert = store.ExpertAction(s.id.group, s.id.uav);
      const uint8_t legal = nets.Mask(store, s.id.group, s.id.uav);
      ++demos;
      if (t.margin_costs == MarginCosts::kNone) {
        int best = -1;
        float best_v = 0;
        for (int a = 0; a < kActions; ++a) {
          if ((legal >> a & 1) == 0 && a != expert) continue;
          const float v = q(a, c) + (a == expert ? 0.0f : t.margin);
          if (best < 0 || v > best_v) {
            best = a;
            best_v = v;
          }
        }
        sum += static_cast<double>(best_v - q(expert, c));
        if (best != expert) {
          b.dq(best, c) += scale;
          b.dq(expert, c) -= scale;
        }
        continue;
      }
      // With the planner's foreseen steps the label is a set: a_E and every legal move
      // foreseen to finish as soon (l = 0). The best of the set must beat every other move
      // a by l(a_E, a): J_E = max_{a outside} [Q(a) + l(a)] − max_{a in the set} Q(a), ≥ 0.
      int ok = expert, bad = -1;
      float bad_v = 0;
      for (int a = 0; a < kActions; ++a) {
        if (a == expert || (legal >> a & 1) == 0) continue;
        const float l =
            MarginOf(t.margin_costs, t.margin, store.ExtraSteps(s.id.group, s.id.uav, a));
        if (l == 0.0f) {
          if (q(a, c) > q(ok, c)) ok = a;
        } else if (bad < 0 || q(a, c) + l > bad_v) {
          bad = a;
          bad_v = q(a, c) + l;
        }
      }
      if (bad >= 0 && bad_v > q(ok, c)) {
        sum += static_cast<double>(bad_v - q(ok, c));
        b.dq(bad, c) += scale;
        b.dq(ok, c) -= scale;
      }
    }
    b.margin_loss = demos > 0 ? sum / demos : 0.0;
  }
  net.online.Backward(b.dq);
  net.adam.Step();
}

MarginCosts ParseMarginCosts(const std::string& name) {
  if (name == "ties") return MarginCosts::kTies;
  if (name == "steps") return MarginCosts::kSteps;
  SERT_CHECK(name == "none");  // LearnerConfig's Choice admits only these
  return MarginCosts::kNone;
}

}  // namespace sert::agents
