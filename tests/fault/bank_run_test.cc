// Policy-bank run directories (train/policy_bank_run.h): `--fleet-sizes` parsing, one
// sub-run per fleet size without faults, and loading the bank back for evaluation.
#include "sert/train/policy_bank_run.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "fault_test_util.h"
#include "sert/core/error.h"

namespace sert::train {
namespace {

using fault::testing::OpenScenario;
using fault::testing::ProcessTempDir;

TEST(FleetSizes, ParsesDistinctSizes) {
  EXPECT_EQ(ParseFleetSizes("1,2,3"), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(ParseFleetSizes("3"), (std::vector<int>{3}));
  EXPECT_THROW(ParseFleetSizes("1,x"), InputError);
  EXPECT_THROW(ParseFleetSizes("0,2"), InputError);
  EXPECT_THROW(ParseFleetSizes("2,2"), InputError);
  EXPECT_THROW(ParseFleetSizes(""), InputError);
}

TEST(BankRun, OneFaultFreeSubRunPerFleetSize) {
  RunConfig cfg;
  cfg.scenario = OpenScenario(3, 3, {{0, 0}, {2, 2}, {0, 2}});
  cfg.scenario.faults.failure.push_back({.uav = 2, .at_step = 1, .after_cells = -1});
  cfg.learner.hidden = {8};
  cfg.learner.mixer_hidden = 8;
  cfg.train.episodes = 2;
  cfg.train.threads = 1;
  const RunConfig member = BankMemberConfig(cfg, 2);
  EXPECT_EQ(member.scenario.fleet.uavs, 2);
  EXPECT_EQ(member.scenario.fleet.starts.size(), 2u);
  EXPECT_FALSE(member.scenario.faults.Any());
  // Mid-mission starts train the survivors' networks only; the whole fleet's starts afresh.
  RunConfig mid = cfg;
  mid.train.midmission_rate = 0.5;
  EXPECT_EQ(BankMemberConfig(mid, 1).train.midmission_rate, 0.5);
  EXPECT_EQ(BankMemberConfig(mid, 2).train.midmission_rate, 0.5);
  EXPECT_EQ(BankMemberConfig(mid, 3).train.midmission_rate, 0.0);
  EXPECT_EQ(ConfigHash(BankMemberConfig(mid, 3)), ConfigHash(BankMemberConfig(cfg, 3)));

  const std::string dir = (ProcessTempDir() / "bank").string();
  TrainOptions options;
  options.progress = false;
  const auto outcomes = TrainBank(cfg, {1, 3}, "", dir, options);
  ASSERT_EQ(outcomes.size(), 2u);
  EXPECT_TRUE(outcomes[0].finished);
  EXPECT_TRUE(IsBankRun(dir));
  EXPECT_EQ(BankFleetSizes(dir), (std::vector<int>{1, 3}));
  EXPECT_EQ(ReadRunConfig(BankMemberDir(dir, 1)).scenario.fleet.uavs, 1);
  EXPECT_EQ(RunForFleet(dir, 3), BankMemberDir(dir, 3));
  EXPECT_THROW(RunForFleet(dir, 2), InputError);
  EXPECT_EQ(RunForFleet(BankMemberDir(dir, 1), 1), BankMemberDir(dir, 1));  // an ordinary run
  EXPECT_THROW(TrainBank(cfg, {1}, "", dir, options), InputError);          // already a run

  const fault::PolicyBank bank = LoadPolicyBank(dir, cfg.scenario, "", 3);
  ASSERT_EQ(bank.learners().size(), 1u);
  ASSERT_NE(bank.Find(1), nullptr);
  EXPECT_EQ(bank.Find(1)->num_uavs(), 1);
  EXPECT_EQ(bank.Find(3), nullptr);
  EXPECT_TRUE(LoadPolicyBank(BankMemberDir(dir, 1), cfg.scenario, "", 1).empty());
}

}  // namespace
}  // namespace sert::train
