// Mid-mission starts for training (see midmission_start.h; DESIGN.md §4).
#include "sert/train/midmission_start.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "sert/core/rng.h"

namespace sert::train {

namespace {
constexpr uint64_t kMidMissionStream = 0x4D1D'5747ULL;
constexpr int kMaxWalkers = 3;
}  // namespace

const std::vector<int>& MidMissionStart::Draw(const TrainConfig& cfg, const world::Env& env,
                                              uint64_t episode_seed) {
  std::vector<int>& out = cells_;
  out.clear();
  if (cfg.midmission_rate <= 0.0) return out;
  Rng rng(DeriveSeed(episode_seed, kMidMissionStream));
  if (rng.Uniform() >= cfg.midmission_rate) return out;

  const world::GridMap& truth = env.truth();
  const int cells = env.world().cells();
  std::vector<uint8_t>& covered = covered_;
  covered.assign(static_cast<size_t>(cells), 0);
  std::vector<int>& open = open_;  // cells to cover that nobody covered yet
  open.clear();
  for (int c = 0; c < cells; ++c) {
    if (!env.NeedsCover(c)) continue;
    if (env.Covered(truth.At(c))) {
      covered[static_cast<size_t>(c)] = 1;
    } else {
      open.push_back(c);
    }
  }
  const int remaining = static_cast<int>(open.size());
  const int most = std::min(remaining - 1,
                            static_cast<int>(std::floor(cfg.midmission_max_fraction * remaining)));
  if (most < 1) return out;
  const int target = 1 + static_cast<int>(rng.UniformInt(static_cast<uint32_t>(most)));

  auto mark = [&](int c) {
    if (covered[static_cast<size_t>(c)] != 0) return;
    covered[static_cast<size_t>(c)] = 1;
    out.push_back(c);
  };
  const int walkers = 1 + static_cast<int>(rng.UniformInt(kMaxWalkers));
  std::vector<world::Pos>& at = walkers_;
  at.clear();
  for (int w = 0; w < walkers && static_cast<int>(out.size()) < target; ++w) {
    const int c = open[rng.UniformInt(static_cast<uint32_t>(open.size()))];
    at.push_back(truth.At(c));
    mark(c);
  }
  // A walker shut in a covered region wanders there; the bound ends the draw with what it has.
  const int64_t max_moves = int64_t{16} * cells * walkers;
  std::array<int, 4> fresh{}, any{};
  for (int64_t move = 0; static_cast<int>(out.size()) < target && move < max_moves; ++move) {
    world::Pos& p = at[static_cast<size_t>(move % static_cast<int64_t>(at.size()))];
    int n_fresh = 0, n_any = 0;
    for (int m = 0; m < 4; ++m) {
      const world::Pos q = world::Apply(p, static_cast<world::Move>(m));
      if (!truth.InBounds(q)) continue;
      const int k = truth.Index(q);
      if (!env.NeedsCover(k)) continue;
      any[static_cast<size_t>(n_any++)] = k;
      if (covered[static_cast<size_t>(k)] == 0) fresh[static_cast<size_t>(n_fresh++)] = k;
    }
    if (n_any == 0) continue;  // a single-cell region: this walker stays
    const int next = n_fresh > 0 ? fresh[rng.UniformInt(static_cast<uint32_t>(n_fresh))]
                                 : any[rng.UniformInt(static_cast<uint32_t>(n_any))];
    p = truth.At(next);
    mark(next);
  }
  return out;
}

}  // namespace sert::train
