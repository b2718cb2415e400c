// A model of the window observation flies other grids and fleets (learner.h LoadModel,
// learner_io.h CheckModelFits): its primary networks load into a learner built for another
// grid (the window frame's size does not depend on it) and, shared by the UAVs, for another
// fleet; the mixer, which reads the whole grid and weighs each UAV, does not, and
// MixerTrained() says so — unless it reads the summary state (learner.mixer_state), whose size
// does not depend on the grid: then it loads on any grid with the model's fleet, and with
// per-UAV weights (learner.mixer_per_uav) on any fleet as well. Models whose
// observation covers the whole grid, or per-UAV networks of another fleet, stay refused with a
// message naming the file and the size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <span>
#include <vector>

#include "agents_test_util.h"
#include "common/test_helpers.h"
#include "sert/core/error.h"

namespace sert::agents {
namespace {

using testing::TempDir;
using testing::TinyConfig;
using testing::TinyReplay;

LearnerConfig WindowConfig(bool shared) {
  LearnerConfig cfg = TinyConfig("sert-dqn");
  cfg.observation = "window";
  cfg.window_radius = 2;
  cfg.coarse_radius = 1;
  cfg.shared_network = shared;
  return cfg;
}

// Q of UAV `uav` on a view of an open rows x cols grid: the UAV at (1, 1), another at (0, 2),
// the cell (1, 2) covered.
// Q_net(v, ·) of learner `l` on one view the test built.
std::array<float, 4> QOf(Learner& l, const world::LocalView& v, int net = 0) {
  std::array<float, 4> q{};
  l.ViewValues(std::span<const int>(&net, 1), std::span<const world::LocalView>(&v, 1), nullptr,
               std::span<std::array<float, 4>>(&q, 1), {});
  return q;
}

std::array<float, 4> QOnAView(Learner& l, int rows, int cols, int uav) {
  std::vector<uint8_t> cdm(static_cast<size_t>(rows * cols), 0);
  cdm[static_cast<size_t>(1 * cols + 2)] = static_cast<uint8_t>(world::Cell::kCovered);
  const world::Pos others[1] = {{0, 2}};
  world::LocalView v;
  v.rows = rows;
  v.cols = cols;
  v.cdm = cdm.data();
  v.self = {1, 1};
  v.others = others;
  v.num_others = 1;
  return QOf(l, v, uav);
}

TEST(SizeFreeModel, AWindowModelFliesAnotherGridAndFleetWithoutItsMixer) {
  const auto small = testing::MakeTestWorld(4, 4, 2);
  const auto trained = MakeLearner(WindowConfig(true), TinyReplay(), *small, 7, 1);
  TempDir dir;
  const std::string model = dir.Sub("model.safetensors");
  trained->SaveModel(model, {});

  // The same size: everything loads, the mixer included.
  const auto same = MakeLearner(WindowConfig(true), TinyReplay(), *small, 99, 1);
  same->LoadModel(model);
  EXPECT_TRUE(same->MixerTrained());

  // Another grid and another fleet: the shared network loads and values a view as the trained
  // learner does; the mixer stays untrained and gives no weights.
  const auto large = testing::MakeTestWorld(7, 6, 3);
  const auto other = MakeLearner(WindowConfig(true), TinyReplay(), *large, 99, 1);
  const auto before = QOnAView(*other, 7, 6, 1);
  other->LoadModel(model);
  EXPECT_FALSE(other->MixerTrained());
  const auto after = QOnAView(*other, 7, 6, 1);
  EXPECT_NE(before, after);
  // The same network: the trained learner values the same 7 x 6 view alike.
  EXPECT_EQ(after, QOnAView(*trained, 7, 6, 1));
  std::array<float, 4> q{};
  std::array<float, 3> w{};
  world::GlobalView g;
  g.rows = 7;
  g.cols = 6;
  g.uavs = 3;
  std::vector<uint8_t> cdm(42, 0);
  const world::Pos positions[3] = {{0, 0}, {1, 1}, {2, 2}};
  g.cdm = cdm.data();
  g.positions = positions;
  world::LocalView v;
  v.rows = 7;
  v.cols = 6;
  v.cdm = cdm.data();
  v.self = {1, 1};
  const int net = 0;
  EXPECT_FALSE(other->ViewValues(std::span<const int>(&net, 1),
                                 std::span<const world::LocalView>(&v, 1), &g,
                                 std::span<std::array<float, 4>>(&q, 1), w));
}

TEST(SizeFreeModel, WholeGridObservationsAndPerUavNetworksKeepTheirSize) {
  const auto small = testing::MakeTestWorld(4, 4, 2);
  TempDir dir;
  // Absolute planes cover the grid: another grid is refused, naming both sizes.
  LearnerConfig absolute = TinyConfig("sert-dqn");
  absolute.shared_network = true;
  const std::string a = dir.Sub("absolute.safetensors");
  MakeLearner(absolute, TinyReplay(), *small, 1, 1)->SaveModel(a, {});
  const auto bigger = testing::MakeTestWorld(5, 5, 2);
  try {
    MakeLearner(absolute, TinyReplay(), *bigger, 1, 1)->LoadModel(a);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(a), std::string::npos) << msg;
    EXPECT_NE(msg.find("trained on 4 x 4 cells"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(this scenario: 5 x 5"), std::string::npos) << msg;
  }
  // ... and another fleet is fine for its shared network.
  const auto three = testing::MakeTestWorld(4, 4, 3);
  const auto l3 = MakeLearner(absolute, TinyReplay(), *three, 1, 1);
  l3->LoadModel(a);
  EXPECT_FALSE(l3->MixerTrained());
  // Per-UAV window networks fly another grid, not another fleet.
  const std::string p = dir.Sub("per-uav.safetensors");
  MakeLearner(WindowConfig(false), TinyReplay(), *small, 1, 1)->SaveModel(p, {});
  MakeLearner(WindowConfig(false), TinyReplay(), *bigger, 1, 1)->LoadModel(p);
  try {
    MakeLearner(WindowConfig(false), TinyReplay(), *three, 1, 1)->LoadModel(p);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trained with 2 per-UAV networks"), std::string::npos)
        << e.what();
  }
}

// The mixer's weights of a view of `rows` x `cols` whose map is a 4 x 4 pattern scaled up by
// rows / 4, with UAVs at the centres of the pattern's cells (0, 1), (3, 2) and (2, 0): the same
// summary state at every scale (world/global_summary_test.cc). A fleet of more than 3 has its
// other slots failed.
std::vector<float> WeightsOnAScaledView(Learner& l, int rows, int uavs = 3) {
  const int k = rows / 4;
  const uint8_t pattern[16] = {1, 0, 2, 0, 0, 1, 1, 0, 2, 2, 0, 1, 0, 0, 0, 0};
  std::vector<uint8_t> cdm(static_cast<size_t>(rows * rows));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < rows; ++c)
      cdm[static_cast<size_t>(r * rows + c)] = pattern[(r / k) * 4 + c / k];
  }
  auto at = [&](int r, int c) {
    return world::Pos{static_cast<int16_t>(k * r + k / 2), static_cast<int16_t>(k * c + k / 2)};
  };
  std::vector<world::Pos> positions(static_cast<size_t>(uavs), world::kNoPos);
  const world::Pos flying[3] = {at(0, 1), at(3, 2), at(2, 0)};
  for (int i = 0; i < std::min(uavs, 3); ++i) positions[static_cast<size_t>(i)] = flying[i];
  world::GlobalView g;
  g.rows = g.cols = rows;
  g.uavs = uavs;
  g.cdm = cdm.data();
  g.positions = positions.data();
  world::LocalView v;
  v.rows = v.cols = rows;
  v.cdm = cdm.data();
  v.self = positions[0];
  const int net = 0;
  std::array<float, 4> q{};
  std::vector<float> w(static_cast<size_t>(uavs));
  EXPECT_TRUE(l.ViewValues(std::span<const int>(&net, 1), std::span<const world::LocalView>(&v, 1),
                           &g, std::span<std::array<float, 4>>(&q, 1), w));
  return w;
}

// A learner of config `cfg` loading `file`: an InputError naming the file and holding `message`.
struct Refusal {
  LearnerConfig cfg;
  std::string file, message;
};

void ExpectRefused(std::span<const Refusal> cases, const world::World& world) {
  for (const auto& c : cases) {
    try {
      MakeLearner(c.cfg, TinyReplay(), world, 1, 1)->LoadModel(c.file);
      ADD_FAILURE() << "no error for " << c.file;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.file), std::string::npos) << msg;
      EXPECT_NE(msg.find(c.message), std::string::npos) << msg;
    }
  }
}

LearnerConfig SummaryConfig() {
  LearnerConfig cfg = WindowConfig(true);
  cfg.mixer_state = "summary";
  cfg.state_blocks = 4;
  return cfg;
}

TEST(SizeFreeModel, ASummaryMixerFliesAnotherGridAndWeighsItsUavsAsTrained) {
  const auto small = testing::MakeTestWorld(4, 4, 3);
  const auto trained = MakeLearner(SummaryConfig(), TinyReplay(), *small, 7, 1);
  TempDir dir;
  const std::string model = dir.Sub("model.safetensors");
  trained->SaveModel(model, {});
  const auto want = WeightsOnAScaledView(*trained, 4);

  // On 12 x 12 the mixer loads (its input has the same size) and weighs the scaled view's UAVs
  // exactly as the trained learner weighs the original's.
  const auto large = testing::MakeTestWorld(12, 12, 3);
  const auto flown = MakeLearner(SummaryConfig(), TinyReplay(), *large, 99, 1);
  const auto before = WeightsOnAScaledView(*flown, 12);
  flown->LoadModel(model);
  EXPECT_TRUE(flown->MixerTrained());
  EXPECT_NE(before, want);
  EXPECT_EQ(WeightsOnAScaledView(*flown, 12), want);

  // A curriculum's start (train.init_from) takes the mixer too.
  const auto curriculum = MakeLearner(SummaryConfig(), TinyReplay(), *large, 5, 1);
  curriculum->InitFrom(model);
  EXPECT_TRUE(curriculum->MixerTrained());
  EXPECT_EQ(WeightsOnAScaledView(*curriculum, 12), want);

  // Its output is one weight per UAV: another fleet flies without it.
  const auto four = testing::MakeTestWorld(12, 12, 4);
  const auto other_fleet = MakeLearner(SummaryConfig(), TinyReplay(), *four, 1, 1);
  other_fleet->LoadModel(model);
  EXPECT_FALSE(other_fleet->MixerTrained());
}

TEST(SizeFreeModel, AMixerOfTheOtherStateIsRefusedNamingBoth) {
  const auto small = testing::MakeTestWorld(4, 4, 3);
  TempDir dir;
  const std::string summary = dir.Sub("summary.safetensors");
  const std::string grid = dir.Sub("grid.safetensors");
  MakeLearner(SummaryConfig(), TinyReplay(), *small, 1, 1)->SaveModel(summary, {});
  MakeLearner(WindowConfig(true), TinyReplay(), *small, 1, 1)->SaveModel(grid, {});
  LearnerConfig other_blocks = SummaryConfig();
  other_blocks.state_blocks = 5;
  const Refusal cases[] = {
      {WindowConfig(true), summary,
       "the file's mixer reads a summary of 4 x 4 blocks (learner.mixer_state = \"summary\", "
       "state_blocks = 4), this learner's reads the grid"},
      {SummaryConfig(), grid, "the file's mixer reads the grid (learner.mixer_state = \"grid\")"},
      {other_blocks, summary, "this learner's reads a summary of 5 x 5 blocks"},
  };
  ExpectRefused(cases, *small);
  // A curriculum may start a summary mixer from a grid model's primary networks: the mixer
  // stays as initialised.
  const auto large = testing::MakeTestWorld(12, 12, 3);
  const auto fresh = MakeLearner(SummaryConfig(), TinyReplay(), *large, 5, 1);
  const auto w0 = WeightsOnAScaledView(*fresh, 12);
  fresh->InitFrom(grid);
  EXPECT_EQ(WeightsOnAScaledView(*fresh, 12), w0);
  // ... and so does a mixer of another width.
  LearnerConfig wider = SummaryConfig();
  wider.mixer_hidden = 24;
  const auto other_width = MakeLearner(wider, TinyReplay(), *large, 5, 1);
  const auto w1 = WeightsOnAScaledView(*other_width, 12);
  other_width->InitFrom(summary);
  EXPECT_EQ(WeightsOnAScaledView(*other_width, 12), w1);
}

// learner.idle_input: the window's idle scalar is one more input of the networks, written in
// the model's metadata; a file that differs is refused naming the key, and the model still
// flies another grid.
TEST(SizeFreeModel, TheIdleInputIsPartOfTheModel) {
  const auto small = testing::MakeTestWorld(4, 4, 2);
  LearnerConfig idle = WindowConfig(true);
  idle.idle_input = true;
  TempDir dir;
  const std::string with = dir.Sub("idle.safetensors");
  const std::string without = dir.Sub("plain.safetensors");
  const auto trained = MakeLearner(idle, TinyReplay(), *small, 7, 1);
  trained->SaveModel(with, {});
  MakeLearner(WindowConfig(true), TinyReplay(), *small, 7, 1)->SaveModel(without, {});
  const Refusal cases[] = {
      {WindowConfig(true), with,
       "the file's networks read the idle input, this learner's do not (learner.idle_input = "
       "false)"},
      {idle, without,
       "the file's networks do not read the idle input, this learner's do (learner.idle_input = "
       "true)"},
  };
  ExpectRefused(cases, *small);

  const auto large = testing::MakeTestWorld(9, 9, 3);
  const auto flown = MakeLearner(idle, TinyReplay(), *large, 1, 1);
  flown->LoadModel(with);
  // The input reaches the network: the same view with and without idle steps.
  std::vector<uint8_t> cdm(81, 0);
  world::LocalView v;
  v.rows = v.cols = 9;
  v.cdm = cdm.data();
  v.self = {4, 4};
  auto q = [&](int idle_steps) {
    v.idle_steps = idle_steps;
    return QOf(*flown, v);
  };
  EXPECT_NE(q(0), q(32));
  EXPECT_EQ(q(32), q(100));  // saturated
}

// The move-prior tests' view: UAV at (1, 2) on 6 x 6, cells (1, 1) and (1, 2) covered, so
// the nearest cells left lie up, in row 0.
struct PriorView {
  std::vector<uint8_t> cdm = std::vector<uint8_t>(36, 0);
  world::LocalView v;
  explicit PriorView(world::ObsSpec frame) {
    cdm[1 * 6 + 1] = cdm[1 * 6 + 2] = static_cast<uint8_t>(world::Cell::kCovered);
    v.rows = v.cols = 6;
    v.cdm = cdm.data();
    v.self = {1, 2};
    v.frame = frame;
  }
};

// learner.move_prior: each Q-value is the network's plus β times the window's scalar for that
// move toward the nearest cell left, in acting as in the saved model's metadata.
TEST(SizeFreeModel, TheMovePriorAddsTheMoveScalarsToTheQValues) {
  const auto world = testing::MakeTestWorld(6, 6, 2);
  LearnerConfig prior = WindowConfig(true);
  prior.move_prior = 0.75;
  const auto plain = MakeLearner(WindowConfig(true), TinyReplay(), *world, 3, 1);
  const auto with = MakeLearner(prior, TinyReplay(), *world, 3, 1);  // the same weights
  const PriorView view(prior.Frame());
  std::vector<float> obs(static_cast<size_t>(world::LocalObsSize(6, 6, view.v.frame)));
  world::EncodeLocal(view.v, obs.data());
  const int at = world::WindowMoveScalarOffset(view.v.frame);
  const auto a = QOf(*plain, view.v), b = QOf(*with, view.v);
  for (int m = 0; m < 4; ++m) {
    EXPECT_NEAR(b[m] - a[m], 0.75f * obs[static_cast<size_t>(at + m)], 1e-5f) << m;
  }
  EXPECT_EQ(obs[static_cast<size_t>(at)], 1.0f);  // up, towards the uncovered row 0
  TempDir dir;
  const std::string file = dir.Sub("prior.safetensors");
  with->SaveModel(file, {});
  const Refusal cases[] = {
      {WindowConfig(true), file,
       "the file's networks were trained with learner.move_prior = 0.75, this learner's is 0"},
  };
  ExpectRefused(cases, *world);
  MakeLearner(prior, TinyReplay(), *world, 1, 1)->LoadModel(file);
}

// Learner::SetMovePrior flies trained networks with another prior than they were trained
// with (sert eval --move-prior): a model saved without it gives, after SetMovePrior(0.75), the
// Q-values of the same weights built with 0.75, and back at 0 its own; the config follows, a
// value out of range or another frame is refused in one line.
TEST(SizeFreeModel, SetMovePriorFliesAModelWithAnotherPrior) {
  const auto world = testing::MakeTestWorld(6, 6, 2);
  LearnerConfig prior = WindowConfig(true);
  prior.move_prior = 0.75;
  const auto plain = MakeLearner(WindowConfig(true), TinyReplay(), *world, 3, 1);
  const auto with = MakeLearner(prior, TinyReplay(), *world, 3, 1);
  TempDir dir;
  const std::string file = dir.Sub("plain.safetensors");
  plain->SaveModel(file, {});
  const auto flown = MakeLearner(WindowConfig(true), TinyReplay(), *world, 9, 1);
  flown->LoadModel(file);
  const PriorView view(prior.Frame());
  auto q = [&](Learner& l) { return QOf(l, view.v); };
  const auto own = q(*flown);
  EXPECT_EQ(own, q(*plain));
  flown->SetMovePrior(0.75);
  EXPECT_EQ(flown->config().move_prior, 0.75);
  EXPECT_EQ(q(*flown), q(*with));
  EXPECT_NE(q(*flown), own);
  flown->SetMovePrior(0);
  EXPECT_EQ(q(*flown), own);

  auto refusal = [](const std::function<void()>& f, const std::string& want) {
    const std::string msg = testutil::ErrorOf(f);
    EXPECT_NE(msg.find(want), std::string::npos) << msg;
  };
  refusal([&] { flown->SetMovePrior(-1); }, "a move prior of -1 is outside [0, 100]");
  refusal([&] { flown->SetMovePrior(std::nan("")); }, "is outside [0, 100]");
  LearnerConfig local = WindowConfig(true);
  local.observation = "absolute";
  const auto absolute = MakeLearner(local, TinyReplay(), *world, 3, 1);
  refusal([&] { absolute->SetMovePrior(1); },
          "this learner's observation is \"absolute\", not \"window\"");
  absolute->SetMovePrior(0);  // nothing to add
}

LearnerConfig PerUavConfig() {
  LearnerConfig cfg = SummaryConfig();
  cfg.uav_id_input = false;
  cfg.mixer_per_uav = true;
  return cfg;
}

TEST(SizeFreeModel, APerUavMixerFliesAnyFleetAndWeighsEachUavByItsOwnSlot) {
  const auto small = testing::MakeTestWorld(4, 4, 3);
  const auto trained = MakeLearner(PerUavConfig(), TinyReplay(), *small, 7, 1);
  TempDir dir;
  const std::string model = dir.Sub("model.safetensors");
  trained->SaveModel(model, {});
  const auto want = WeightsOnAScaledView(*trained, 4);

  // Five UAVs on 12 x 12, two of them failed: the mixer loads, and the three flying UAVs weigh
  // as the trained fleet's three do (a failed slot adds nothing to the blocks).
  const auto five = testing::MakeTestWorld(12, 12, 5);
  const auto flown = MakeLearner(PerUavConfig(), TinyReplay(), *five, 99, 1);
  flown->LoadModel(model);
  EXPECT_TRUE(flown->MixerTrained());
  const auto got = WeightsOnAScaledView(*flown, 12, 5);
  EXPECT_EQ(std::vector<float>(got.begin(), got.begin() + 3), want);
  EXPECT_EQ(got[3], got[4]);  // two failed slots read the same input

  // A curriculum's start on another fleet takes the mixer too, and so does a smaller fleet.
  const auto curriculum = MakeLearner(PerUavConfig(), TinyReplay(), *five, 5, 1);
  curriculum->InitFrom(model);
  EXPECT_TRUE(curriculum->MixerTrained());
  EXPECT_EQ(WeightsOnAScaledView(*curriculum, 12, 5), got);
  const auto two = testing::MakeTestWorld(8, 8, 2);
  const auto smaller = MakeLearner(PerUavConfig(), TinyReplay(), *two, 1, 1);
  smaller->LoadModel(model);
  EXPECT_TRUE(smaller->MixerTrained());

  // The fleet's mixer and the per-UAV one refuse each other's files, naming both.
  const std::string fleet = dir.Sub("fleet.safetensors");
  LearnerConfig fleet_cfg = PerUavConfig();
  fleet_cfg.mixer_per_uav = false;
  MakeLearner(fleet_cfg, TinyReplay(), *small, 1, 1)->SaveModel(fleet, {});
  const Refusal cases[] = {
      {fleet_cfg, model,
       "the file's mixer gives each UAV's weight from its own slot, this learner's the fleet's "
       "at once (learner.mixer_per_uav = false)"},
      {PerUavConfig(), fleet,
       "the file's mixer gives the fleet's weights at once, this learner's each UAV's from its "
       "own slot (learner.mixer_per_uav = true)"},
  };
  ExpectRefused(cases, *small);
}

}  // namespace
}  // namespace sert::agents
