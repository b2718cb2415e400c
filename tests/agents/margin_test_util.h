// Helpers of the margin tests (shared_nstep_margin_test.cc, joint_margin_test.cc): the shared
// network of a saved learner state, and the large-margin losses a one-sample batch can take,
// recomputed by hand from the stored transitions.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "agents_test_util.h"
#include "sert/agents/primary_networks.h"

namespace sert::agents::testing {

// The shared network of a saved state: input = observation + one-hot UAV index.
struct SharedNet {
  SharedNet(const SafetensorsFile& file, const std::string& path, bool target,
            std::vector<int> sizes)
      : store(std::make_unique<nn::ParamStore>()), mlp(*store, "shared", std::move(sizes), 4, 1) {
    nn::CopyParams(file, target ? "shared.target." : "shared.", path, *store);
  }
  std::array<float, 4> Q(std::vector<float> obs, int uav) {
    obs.resize(obs.size() + kSharedNetworkSlots, 0.0f);
    obs[obs.size() - kSharedNetworkSlots + static_cast<size_t>(uav)] = 1.0f;
    const nn::ConstMatrixMap in(obs.data(), static_cast<Eigen::Index>(obs.size()), 1);
    const auto out = mlp.Forward(in);
    return {out(0, 0), out(1, 0), out(2, 0), out(3, 0)};
  }
  std::unique_ptr<nn::ParamStore> store;
  nn::Mlp mlp;
};

inline std::vector<int> SharedSizes(const LearnerConfig& cfg, int rows, int cols) {
  std::vector<int> sizes = {world::LocalObsSize(rows, cols, cfg.Frame()) + kSharedNetworkSlots};
  sizes.insert(sizes.end(), cfg.hidden.begin(), cfg.hidden.end());
  sizes.push_back(4);
  return sizes;
}

inline bool MatchesOne(double got, const std::vector<double>& candidates) {
  for (double c : candidates) {
    if (std::abs(got - c) <= 2e-5 * std::max(1.0, std::abs(c))) return true;
  }
  return false;
}

// DQfD's margin max_a [Q(s, a) + l(a_E, a)] − Q(s, a_E) of every transition of the two UAVs
// in groups [0, end), with the demonstrated move (the stored action, or a planner's label) as
// a_E and the stored legal moves: the values a one-sample batch's margin loss can take. With
// `margin_costs` "none", l = 0.8 for every other move. Otherwise (learner.margin_costs) the
// label is a set, a_E and the legal moves the planner foresaw finishing as soon (l = 0), and
// the margin is max(0, max_{a outside} [Q(a) + l(a)] − max_{a in the set} Q(a)), with
// l(a) = 0.8 · [extra > 0] ("ties") or 0.8 · extra ("steps"), and 0.8 for a move without
// foreseen steps; with "none" the set is a_E alone and the two forms agree.
inline std::vector<double> MarginsOn(SharedNet& online, const replay::TransitionStore& s,
                                     int64_t end, const std::string& margin_costs = "none") {
  std::vector<double> margins;
  for (int64_t g = 0; g < end; ++g) {
    if (!s.IsTransitionGroup(g)) continue;
    for (int u = 0; u < 2; ++u) {
      const auto q = online.Q(StoredLocal(s, g, u), u);
      const int expert = s.ExpertAction(g, u);
      const uint8_t legal = s.LegalMask(g, u);
      double in_set = q[static_cast<size_t>(expert)];
      double outside = -1e30;
      for (int a = 0; a < 4; ++a) {
        if ((legal >> a & 1) == 0 || a == expert) continue;
        const int extra = margin_costs == "none" ? -1 : s.ExtraSteps(g, u, a);
        const double l = extra < 0                ? 0.8
                         : margin_costs == "ties" ? (extra > 0 ? 0.8 : 0.0)
                                                  : 0.8 * extra;
        if (l == 0) {
          in_set = std::max(in_set, static_cast<double>(q[static_cast<size_t>(a)]));
        } else {
          outside = std::max(outside, q[static_cast<size_t>(a)] + l);
        }
      }
      margins.push_back(std::max(0.0, outside - in_set));
    }
  }
  return margins;
}

}  // namespace sert::agents::testing
