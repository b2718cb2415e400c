// Paired statistics of the fault experiments (see paired.h).
#include "sert/experiments/paired.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "sert/experiments/algorithms.h"
#include "sert/experiments/report.h"
#include "sert/experiments/stats.h"

namespace sert::experiments {

using nlohmann::json;

namespace {

constexpr const char* kPlus = "sert-dqn+";
constexpr const char* kStale = "sert-dqn";
// The loop-guarded execution and the plain one of the same networks (algorithms.h).
constexpr std::array<std::pair<const char*, const char*>, 2> kGuardPairs = {
    {{"sert-dqn+guard", "sert-dqn+"}, {"sert-dqn-guard", "sert-dqn"}}};
constexpr const char* kBothFinish = "coverage_time_s_both_finish";
const std::vector<std::string>& PairedMetrics() {
  static const std::vector<std::string> kMetrics = {"coverage_time_s", kBothFinish,
                                                    "mission_time_s", "overlap_cells", "success"};
  return kMetrics;
}

bool Done(const json& r) { return r.value("status", "") == "done"; }

// The run of (condition, algo, seed) among the results, or null.
const json* FindRun(const std::vector<json>& results, const std::string& cond,
                    const std::string& algo, int seed) {
  for (const json& r : results) {
    if (r["condition"] == cond && r["algo"] == algo && r["seed"] == seed && Done(r)) return &r;
  }
  return nullptr;
}

// Episode pairs of several seeds, per metric: the pooled values and the per-seed means of
// the differences.
class Pairs {
 public:
  void AddSeed(const json& ea, const json& eb) {
    std::map<std::string, std::pair<double, int>> sum;
    const size_t n = std::min(ea.size(), eb.size());
    for (size_t k = 0; k < n; ++k) {
      const json& x = ea[k];
      const json& y = eb[k];
      if (x.value("episode_seed", uint64_t{0}) != y.value("episode_seed", uint64_t{1})) continue;
      auto add = [&](const std::string& name, double va, double vb) {
        a_[name].push_back(va);
        b_[name].push_back(vb);
        auto& s = sum[name];
        s.first += va - vb;
        ++s.second;
      };
      for (const std::string& m : PairedMetrics()) {
        if (m == kBothFinish || !x.contains(m) || !y.contains(m)) continue;
        add(m, x[m].get<double>(), y[m].get<double>());
      }
      if (x.value("success", 0.0) == 1.0 && y.value("success", 0.0) == 1.0) {
        add(kBothFinish, x["coverage_time_s"].get<double>(), y["coverage_time_s"].get<double>());
      }
    }
    for (const auto& [name, s] : sum) seed_diffs_[name].push_back(s.first / s.second);
    ++seeds_;
  }
  int seeds() const { return seeds_; }

  json ToJson() const {
    json out = json::object();
    for (const std::string& m : PairedMetrics()) {
      const auto it = a_.find(m);
      if (it == a_.end()) continue;
      const bool higher = HigherIsBetter(m == kBothFinish ? "coverage_time_s" : m);
      const PairedStats p = PairedOf(it->second, b_.at(m), higher);
      const SeedStats s = StatsOf(seed_diffs_.at(m));
      out[m] = {{"n", p.n},           {"mean", p.mean},
                {"std", p.std},       {"ci95", p.ci95},
                {"wins", p.wins},     {"ties", p.ties},
                {"losses", p.losses}, {"seeds", {{"n", s.n}, {"mean", s.mean}, {"ci95", s.ci95}}}};
    }
    return out;
  }

 private:
  std::map<std::string, std::vector<double>> a_;
  std::map<std::string, std::vector<double>> b_;
  std::map<std::string, std::vector<double>> seed_diffs_;
  int seeds_ = 0;
};

json Head(const Condition& cond) {
  return {{"condition", cond.key}, {"label", cond.label}, {"panel", cond.panel}, {"x", cond.x}};
}

std::string Diff(const json& m) {
  const double mean = m["mean"].get<double>();
  const double ci = m["ci95"].get<double>();
  const int digits = std::abs(mean) >= 10 ? 1 : (std::abs(mean) >= 0.1 ? 2 : 3);
  if (m["n"].get<int>() < 2) return fmt::format("{:+.{}f}", mean, digits);
  return fmt::format("{:+.{}f} ± {:.{}f}", mean, digits, ci, digits);
}

void MetricRows(std::string& md, const std::string& lead, const json& metrics) {
  for (const std::string& m : PairedMetrics()) {
    if (!metrics.contains(m)) continue;
    const json& s = metrics[m];
    AppendMd(md, "| {} | {} | {} | {} | {} | {} / {} / {} |\n", lead, m, s["n"].get<int>(), Diff(s),
             Diff(s["seeds"]), s["wins"].get<int>(), s["ties"].get<int>(), s["losses"].get<int>());
  }
}

}  // namespace

PairedStats PairedOf(const std::vector<double>& a, const std::vector<double>& b,
                     bool higher_is_better) {
  PairedStats p;
  std::vector<double> d;
  d.reserve(a.size());
  for (size_t k = 0; k < a.size() && k < b.size(); ++k) {
    const double x = a[k] - b[k];
    d.push_back(x);
    // Times are whole steps and counts whole numbers: equal values tie exactly.
    if (x == 0) {
      ++p.ties;
    } else if ((x > 0) == higher_is_better) {
      ++p.wins;
    } else {
      ++p.losses;
    }
  }
  const SeedStats s = StatsOf(d);
  p.n = s.n;
  p.mean = s.mean;
  p.std = s.std;
  p.ci95 = s.ci95;
  return p;
}

json PairedSummary(const ExperimentSpec& spec, const std::vector<json>& results) {
  json plus_vs_stale = json::array();
  json faults_vs_nofault = json::array();
  json guard_vs_plain = json::array();
  auto has = [&](const char* algo) {
    return std::find(spec.algorithms.begin(), spec.algorithms.end(), algo) != spec.algorithms.end();
  };
  const bool both = has(kPlus) && has(kStale);
  for (const Condition& cond : spec.conditions) {
    // The guarded execution against the plain one, on every condition (faults or not).
    for (const auto& [guarded, plain] : kGuardPairs) {
      if (!has(guarded) || !has(plain)) continue;
      Pairs pairs;
      for (const json& r : results) {
        if (r["condition"] != cond.key || r["algo"] != guarded || !Done(r)) continue;
        const json* b = FindRun(results, cond.key, plain, r["seed"].get<int>());
        if (b != nullptr) pairs.AddSeed(r["episodes"], (*b)["episodes"]);
      }
      if (pairs.seeds() == 0) continue;
      json c = Head(cond);
      c["a"] = guarded;
      c["b"] = plain;
      c["seeds"] = pairs.seeds();
      c["metrics"] = pairs.ToJson();
      guard_vs_plain.push_back(std::move(c));
    }
    // Seeds of this condition whose runs were evaluated under faults.
    std::set<int> seeds;
    for (const json& r : results) {
      if (r["condition"] == cond.key && Done(r) && r.contains("episodes_nofault")) {
        seeds.insert(r["seed"].get<int>());
      }
    }
    if (seeds.empty()) continue;
    if (both) {
      Pairs pairs;
      int same = 0;
      int compared = 0;
      for (const int seed : seeds) {
        const json* a = FindRun(results, cond.key, kPlus, seed);
        const json* b = FindRun(results, cond.key, kStale, seed);
        if (a == nullptr || b == nullptr) continue;
        pairs.AddSeed((*a)["episodes"], (*b)["episodes"]);
        // The same networks behave the same without faults: a check that the pair is one.
        const json na = a->value("episodes_nofault", json::array());
        const json nb = b->value("episodes_nofault", json::array());
        for (size_t k = 0; k < na.size() && k < nb.size(); ++k) {
          ++compared;
          same += na[k]["coverage_time_s"] == nb[k]["coverage_time_s"] &&
                          na[k]["overlap_cells"] == nb[k]["overlap_cells"]
                      ? 1
                      : 0;
        }
      }
      if (pairs.seeds() > 0) {
        json c = Head(cond);
        c["a"] = kPlus;
        c["b"] = kStale;
        c["seeds"] = pairs.seeds();
        c["same_without_faults"] = compared > 0 ? static_cast<double>(same) / compared : 0.0;
        c["metrics"] = pairs.ToJson();
        plus_vs_stale.push_back(std::move(c));
      }
    }
    for (const std::string& algo : spec.algorithms) {
      Pairs pairs;
      for (const int seed : seeds) {
        const json* r = FindRun(results, cond.key, algo, seed);
        if (r == nullptr || !r->contains("episodes_nofault")) continue;
        pairs.AddSeed((*r)["episodes"], (*r)["episodes_nofault"]);
      }
      if (pairs.seeds() == 0) continue;
      json c = Head(cond);
      c["algo"] = algo;
      c["seeds"] = pairs.seeds();
      c["metrics"] = pairs.ToJson();
      faults_vs_nofault.push_back(std::move(c));
    }
  }
  // Each learned algorithm against each planner of the spec, on the same episodes; in a spec
  // of planners only, its first planner against the others.
  json vs_planners = json::array();
  const bool planners_only =
      std::all_of(spec.algorithms.begin(), spec.algorithms.end(),
                  [](const std::string& a) { return ModeOf(a).kind == EvalKind::kPlanner; });
  for (const Condition& cond : spec.conditions) {
    for (const std::string& algo : spec.algorithms) {
      const bool first = planners_only && algo == spec.algorithms.front();
      if (ModeOf(algo).kind == EvalKind::kPlanner && !first) continue;
      for (const std::string& planner : spec.algorithms) {
        if (ModeOf(planner).kind != EvalKind::kPlanner || planner == algo) continue;
        Pairs pairs;
        for (const json& r : results) {
          if (r["condition"] != cond.key || r["algo"] != algo || !Done(r)) continue;
          const json* b = FindRun(results, cond.key, planner, r["seed"].get<int>());
          if (b != nullptr) pairs.AddSeed(r["episodes"], (*b)["episodes"]);
        }
        if (pairs.seeds() == 0) continue;
        json c = Head(cond);
        c["a"] = algo;
        c["b"] = planner;
        c["seeds"] = pairs.seeds();
        c["metrics"] = pairs.ToJson();
        vs_planners.push_back(std::move(c));
      }
    }
  }
  json out;
  out["statistic"] =
      "per evaluation episode, pooled over seeds: mean of the paired difference (first − "
      "second) with the half-width of its 95 % Student-t interval over the pairs; 'seeds': "
      "the same over the per-seed mean differences; wins / ties / losses of the first "
      "(lower is better, higher for success); coverage_time_s_both_finish: the pairs where "
      "both covered everything";
  out["plus_vs_stale"] = std::move(plus_vs_stale);
  out["faults_vs_nofault"] = std::move(faults_vs_nofault);
  if (!guard_vs_plain.empty()) out["guard_vs_plain"] = std::move(guard_vs_plain);
  if (!vs_planners.empty()) out["learned_vs_planners"] = std::move(vs_planners);
  return out;
}

std::string PairedMarkdown(const json& paired) {
  if (!paired.is_object()) return "";
  const json ps = paired.value("plus_vs_stale", json::array());
  const json fn = paired.value("faults_vs_nofault", json::array());
  const json gp = paired.value("guard_vs_plain", json::array());
  const json lp = paired.value("learned_vs_planners", json::array());
  if (ps.empty() && fn.empty() && gp.empty() && lp.empty()) return "";
  std::string md;
  AppendMd(md, "## Paired comparisons\n\n");
  AppendMd(
      md,
      "Episode by episode on the same evaluation episodes and the same networks (the runs of a "
      "seed train alike from that seed): mean difference (first − second) ± half-width of its "
      "95 % interval over the episode pairs pooled over seeds, the same over the per-seed "
      "mean differences, and wins / ties / losses of the first (lower is better; higher for "
      "success). coverage_time_s_both_finish takes only the pairs where both covered "
      "everything.\n\n");
  if (!ps.empty()) {
    AppendMd(md, "### SERT-DQN+ − SERT-DQN under the faults\n\n");
    AppendMd(md,
             "| condition | metric | pairs | per episode | over seeds | wins / ties / losses |\n");
    AppendMd(md, "|---|---|---|---|---|---|\n");
    for (const json& c : ps) MetricRows(md, c["label"].get<std::string>(), c["metrics"]);
    AppendMd(md, "\n");
    for (const json& c : ps) {
      AppendMd(md,
               "{}: without faults the two runs of a seed give the same coverage time and overlap "
               "on {:.0f} % of the episodes.\n",
               c["label"].get<std::string>(), 100.0 * c["same_without_faults"].get<double>());
    }
    AppendMd(md, "\n");
  }
  if (!fn.empty()) {
    AppendMd(md, "### With the faults − without (same networks, same episodes)\n\n");
    AppendMd(md,
             "| condition / algorithm | metric | pairs | per episode | over seeds | "
             "better / same / worse with faults |\n");
    AppendMd(md, "|---|---|---|---|---|---|\n");
    for (const json& c : fn) {
      MetricRows(md, c["label"].get<std::string>() + " / " + c["algo"].get<std::string>(),
                 c["metrics"]);
    }
    AppendMd(md, "\n");
  }
  if (!lp.empty()) {
    const bool of_planners = ModeOf(lp.front()["a"].get<std::string>()).kind == EvalKind::kPlanner;
    AppendMd(md, "### {} (same episodes)\n\n",
             of_planners ? "The first planner − the others" : "Learned − planners");
    AppendMd(md,
             "| condition / algorithms | metric | pairs | per episode | over seeds | "
             "wins / ties / losses of the {} |\n",
             of_planners ? "first" : "learned");
    AppendMd(md, "|---|---|---|---|---|---|\n");
    for (const json& c : lp) {
      MetricRows(md,
                 fmt::format("{} / {} − {}", c["label"].get<std::string>(),
                             c["a"].get<std::string>(), c["b"].get<std::string>()),
                 c["metrics"]);
    }
    AppendMd(md, "\n");
  }
  if (!gp.empty()) {
    AppendMd(md, "### With the loop guard − without (same networks, same episodes)\n\n");
    AppendMd(md,
             "| condition / algorithms | metric | pairs | per episode | over seeds | "
             "wins / ties / losses of the guard |\n");
    AppendMd(md, "|---|---|---|---|---|---|\n");
    for (const json& c : gp) {
      MetricRows(md,
                 fmt::format("{} / {} − {}", c["label"].get<std::string>(),
                             c["a"].get<std::string>(), c["b"].get<std::string>()),
                 c["metrics"]);
    }
    AppendMd(md, "\n");
  }
  return md;
}

}  // namespace sert::experiments
