// Policy-bank run directories: training and loading (see policy_bank_run.h).
#include "sert/train/policy_bank_run.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sert/core/atomic_file.h"
#include "sert/core/error.h"
#include "sert/train/evaluate.h"

namespace sert::train {

namespace fs = std::filesystem;

std::vector<int> ParseFleetSizes(const std::string& text) {
  std::vector<int> sizes;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    int k = 0;
    try {
      size_t used = 0;
      k = std::stoi(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      ThrowInput("--fleet-sizes '{}': '{}' is not a whole number", text, item);
    }
    if (k < 1 || k > world::kMaxUavs) {
      ThrowInput("--fleet-sizes '{}': {} is outside 1..{}", text, k, world::kMaxUavs);
    }
    if (std::find(sizes.begin(), sizes.end(), k) != sizes.end()) {
      ThrowInput("--fleet-sizes '{}': {} is given twice", text, k);
    }
    sizes.push_back(k);
  }
  if (sizes.empty()) ThrowInput("--fleet-sizes '{}' names no fleet size", text);
  return sizes;
}

RunConfig BankMemberConfig(const RunConfig& cfg, int k) {
  RunConfig member = cfg;
  member.scenario.fleet.uavs = k;
  auto& starts = member.scenario.fleet.starts;
  if (!starts.empty() && static_cast<int>(starts.size()) > k) starts.resize(static_cast<size_t>(k));
  member.scenario.faults = world::FaultConfig{};
  // Mid-mission starts are for the survivors' networks: the member for the whole fleet always
  // flies from the mission start (midmission_start.h).
  if (k >= cfg.scenario.fleet.uavs) member.train.midmission_rate = 0.0;
  return member;
}

std::string BankMemberDir(const std::string& run_dir, int k) {
  return (fs::path(run_dir) / fmt::format("fleet-{}", k)).string();
}

std::vector<TrainOutcome> TrainBank(const RunConfig& cfg, const std::vector<int>& fleet_sizes,
                                    const std::string& config_base_dir, const std::string& run_dir,
                                    const TrainOptions& options) {
  if (fs::exists(fs::path(run_dir) / "bank.json") ||
      fs::exists(fs::path(run_dir) / "config.toml")) {
    ThrowInput("'{}' already holds a run; choose another --out", run_dir);
  }
  fs::create_directories(run_dir);
  WriteFileAtomic(fs::path(run_dir) / "bank.json",
                  nlohmann::json{{"fleet_sizes", fleet_sizes}}.dump(2) + "\n");
  std::vector<TrainOutcome> out;
  for (int k : fleet_sizes) {
    out.push_back(
        Train(BankMemberConfig(cfg, k), config_base_dir, BankMemberDir(run_dir, k), options));
  }
  return out;
}

bool IsBankRun(const std::string& run_dir) { return fs::exists(fs::path(run_dir) / "bank.json"); }

std::vector<int> BankFleetSizes(const std::string& run_dir) {
  const fs::path path = fs::path(run_dir) / "bank.json";
  std::ifstream in(path);
  if (!in) ThrowInput("cannot read {}", path.string());
  std::vector<int> sizes;
  try {
    sizes = nlohmann::json::parse(in).at("fleet_sizes").get<std::vector<int>>();
  } catch (const std::exception& e) {
    ThrowInput("{}: bad bank file, expected {{\"fleet_sizes\": [...]}} ({})", path.string(),
               e.what());
  }
  return sizes;
}

RunScenarioTable ReadRunScenarioTable(const std::string& run_dir) {
  RunScenarioTable out;
  out.member = run_dir;
  if (IsBankRun(run_dir)) {
    const auto sizes = BankFleetSizes(run_dir);
    out.member = BankMemberDir(run_dir, *std::max_element(sizes.begin(), sizes.end()));
  }
  out.path = (fs::path(out.member) / "config.toml").string();
  if (!fs::exists(out.path)) {
    ThrowInput("'{}' is not a run directory: {} is missing", out.member, out.path);
  }
  out.table = config::ParseTomlFile(out.path);
  if (toml::table* train = out.table["train"].as_table()) train->erase("grid_sides");
  return out;
}

std::string RunForFleet(const std::string& run_dir, int k) {
  if (!IsBankRun(run_dir)) return run_dir;
  const auto sizes = BankFleetSizes(run_dir);
  if (std::find(sizes.begin(), sizes.end(), k) == sizes.end()) {
    ThrowInput("bank run '{}' holds no networks for {} UAVs (it has fleet sizes {})", run_dir, k,
               fmt::join(sizes, ","));
  }
  return BankMemberDir(run_dir, k);
}

fault::PolicyBank LoadPolicyBank(const std::string& run_dir, const world::ScenarioConfig& scenario,
                                 const std::string& base_dir, int exclude,
                                 std::optional<double> move_prior) {
  fault::PolicyBank bank;
  if (!IsBankRun(run_dir)) return bank;
  for (int k : BankFleetSizes(run_dir)) {
    if (k == exclude) continue;
    const std::string member = BankMemberDir(run_dir, k);
    const RunConfig cfg = ReadRunConfig(member);
    RunConfig shaped;
    shaped.scenario = scenario;
    shaped = BankMemberConfig(shaped, k);
    const auto w = world::World::Make(shaped.scenario, base_dir);
    auto learner = LoadTrainedLearner(member, cfg, *w);
    if (move_prior) learner->SetMovePrior(*move_prior);
    bank.Add(k, std::move(learner));
  }
  return bank;
}

}  // namespace sert::train
