// report.md (see report.h).
#include "sert/experiments/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "sert/experiments/aggregate.h"
#include "sert/experiments/paired.h"

namespace sert::experiments {

using nlohmann::json;

namespace {

const json* FindCell(const json& summary, const std::string& cond, const std::string& algo) {
  for (const json& c : summary["cells"]) {
    if (c["condition"] == cond && c["algo"] == algo) return &c;
  }
  return nullptr;
}

std::string MeanCi(const json& cell, const std::string& metric) {
  if (!cell["metrics"].contains(metric)) return "–";
  const json& m = cell["metrics"][metric];
  const double mean = m["mean"].get<double>();
  const double ci = m["ci95"].get<double>();
  const int digits = std::abs(mean) >= 100 ? 1 : (std::abs(mean) >= 1 ? 2 : 3);
  if (m["n"].get<int>() < 2) return fmt::format("{:.{}f}", mean, digits);
  return fmt::format("{:.{}f} ± {:.{}f}", mean, digits, ci, digits);
}

bool IsLearned(const std::string& algo) {
  return algo != kLowerBound && ModeOf(algo).kind != EvalKind::kPlanner;
}

// The learner preset a row's networks were trained with, or what the row is.
std::string LearnerOf(const json& summary, const std::string& algo) {
  if (algo == kLowerBound) return "–";
  if (!IsLearned(algo)) return "– (planner)";
  return summary.value("learner_preset", std::string("?"));
}

}  // namespace

bool HigherIsBetter(const std::string& metric) {
  static const std::vector<std::string> kHigher = {
      "joint_return",           "success",       "covered_fraction",     kCoverageAt100s,
      "train_return_last10pct", "covered_cells", "effective_coverage_m2"};
  return std::find(kHigher.begin(), kHigher.end(), metric) != kHigher.end();
}

std::string ReportMarkdown(const ExperimentSpec& spec, const json& summary,
                           const ReportContext& ctx) {
  std::string md;
  AppendMd(md, "# {}: {}\n\n", spec.name, spec.title);
  if (spec.paper_section.empty()) {
    AppendMd(md, "Not in the paper. {}\n\n", spec.description);
  } else {
    AppendMd(md, "Paper §{}. {}\n\n", spec.paper_section, spec.description);
  }

  // ---- what was run ----
  AppendMd(md, "## What was run\n\n");
  AppendMd(md, "| | |\n|---|---|\n");
  const int spec_episodes = (ctx.quick ? spec.quick : spec.full).train_episodes;
  const int episodes = summary["train_episodes"].get<int>();
  AppendMd(md, "| size | {} |\n",
           ctx.quick                   ? "quick (CI size, not the paper's)"
           : episodes != spec_episodes ? "full with shortened training (not the paper's)"
                                       : "full (the paper's)");
  AppendMd(md, "| seeds | {} |\n", summary["seeds"].get<int>());
  // A spec of planners alone trains nothing: no learner rows.
  const bool trains = std::any_of(spec.algorithms.begin(), spec.algorithms.end(),
                                  [](const std::string& a) {
                                    return ModeOf(a).kind != EvalKind::kPlanner;
                                  });
  if (trains) {
    AppendMd(md, "| learner preset | {} (agents/learner_presets.cc; `--learner-preset`) |\n",
             summary.value("learner_preset", std::string("?")));
    if (episodes == spec_episodes) {
      AppendMd(md, "| training episodes per run | {} |\n", episodes);
    } else {
      AppendMd(md,
               "| training episodes per run | {} (--train-episodes; this size's own: {}) |\n",
               episodes, spec_episodes);
    }
  }
  AppendMd(md, "| evaluation episodes per run | {} (fresh seeded episodes, greedy policy) |\n",
           summary["eval_episodes"].get<int>());
  std::string algos;
  for (const auto& a : spec.algorithms) algos += (algos.empty() ? "" : ", ") + a;
  AppendMd(md, "| algorithms | {} (+ the coverage lower bound) |\n", algos);
  std::string conds;
  for (const auto& c : spec.conditions) {
    if (!ctx.conditions_run.empty() &&
        std::find(ctx.conditions_run.begin(), ctx.conditions_run.end(), c.key) ==
            ctx.conditions_run.end()) {
      continue;
    }
    conds += (conds.empty() ? "" : ", ") + c.label;
  }
  AppendMd(md, "| conditions | {} |\n", conds);
  AppendMd(md, "| runs finished | {} of {}{} |\n", ctx.runs_finished, ctx.runs_total,
           ctx.shard.empty() ? "" : " (shard " + ctx.shard + ")");
  AppendMd(md, "| wall time | {:.1f} s |\n", ctx.wall_s);
  AppendMd(md, "| CPU time of the runs | {:.1f} s (one thread per run) |\n\n", ctx.cpu_s);
  if (!ctx.cost.empty()) {
    AppendMd(md, "Training cost per algorithm (measured here; sums over the finished runs):\n\n");
    AppendMd(md, "| algorithm | training env steps | training CPU s | ms per env step |\n");
    AppendMd(md, "|---|---|---|---|\n");
    for (const auto& [algo, c] : ctx.cost) {
      AppendMd(md, "| {} | {} | {:.1f} | {:.3f} |\n", algo, c.env_steps, c.cpu_s,
               c.env_steps > 0 ? 1000.0 * c.cpu_s / static_cast<double>(c.env_steps) : 0.0);
    }
    AppendMd(md, "\n");
  }
  AppendMd(md, "Command:\n\n```sh\n{}\n```\n\n", ctx.command);
  for (const AlgoMode& m : ctx.missing) {
    AppendMd(md, "**Missing: {}** — {}. Its rows are absent from every table and plot below.\n\n",
             m.name, m.missing);
  }
  if (!summary["diverged"].empty()) {
    AppendMd(md, "**Diverged runs** (left out of the statistics):\n\n");
    for (const json& d : summary["diverged"]) {
      AppendMd(md, "- {}: {}\n", d["id"].get<std::string>(), d["error"].get<std::string>());
    }
    AppendMd(md, "\n");
  }

  // ---- measured table ----
  AppendMd(md, "## Measured\n\n");
  AppendMd(md,
           "Mean ± half-width of the 95 % confidence interval over seeds (each seed: the mean over "
           "its evaluation episodes). Two completion times: coverage_time_s, the last free cell "
           "first covered (the paper's T: its episodes end at K_f, when coverage is complete; "
           "censored at the endurance bound when coverage fails), and mission_time_s, with the leg "
           "to the nearest edge that the paper's constraint (5) adds.\n\n");
  std::vector<std::string> cols = spec.metrics;
  // Both completion times, side by side (DESIGN.md §2).
  const auto cov = std::find(cols.begin(), cols.end(), "coverage_time_s");
  if (cov != cols.end() && std::find(cols.begin(), cols.end(), "mission_time_s") == cols.end()) {
    cols.insert(cov + 1, "mission_time_s");
  }
  if (std::find(cols.begin(), cols.end(), "lb_gap") == cols.end()) cols.emplace_back("lb_gap");
  AppendMd(md, "| condition | algorithm | learner |");
  for (const auto& c : cols) AppendMd(md, " {} |", c);
  AppendMd(md, "\n|---|---|---|");
  for (size_t k = 0; k < cols.size(); ++k) AppendMd(md, "---|");
  AppendMd(md, "\n");
  std::vector<std::string> rows = spec.algorithms;
  rows.emplace_back(kLowerBound);
  for (const Condition& cond : spec.conditions) {
    for (const auto& algo : rows) {
      const json* cell = FindCell(summary, cond.key, algo);
      if (cell == nullptr) continue;
      AppendMd(md, "| {} | {} | {} |", cond.label, algo, LearnerOf(summary, algo));
      for (const auto& c : cols) AppendMd(md, " {} |", MeanCi(*cell, c));
      AppendMd(md, "\n");
    }
  }
  AppendMd(md, "\n");
  bool any_train = false;
  for (const json& c : summary["cells"]) {
    any_train = any_train || c["metrics"].contains("train_return_last10pct");
  }
  if (any_train) {
    AppendMd(md,
             "Training return over the last tenth of training (mean ± 95 % CI over seeds):\n\n");
    AppendMd(md, "| condition | algorithm | return |\n|---|---|---|\n");
    for (const Condition& cond : spec.conditions) {
      for (const auto& algo : spec.algorithms) {
        const json* cell = FindCell(summary, cond.key, algo);
        if (cell == nullptr || !(*cell)["metrics"].contains("train_return_last10pct")) continue;
        AppendMd(md, "| {} | {} | {} |\n", cond.label, algo,
                 MeanCi(*cell, "train_return_last10pct"));
      }
    }
    AppendMd(md, "\n");
  }

  // ---- paper numbers ----
  if (!spec.paper.empty()) {
    AppendMd(md, "## Beside the paper\n\n");
    AppendMd(md, "| condition | algorithm | metric | paper | measured | measured − paper |\n");
    AppendMd(md, "|---|---|---|---|---|---|\n");
    for (const PaperValue& p : spec.paper) {
      const json* cell = FindCell(summary, p.condition, p.algo);
      if (cell == nullptr || !(*cell)["metrics"].contains(p.metric)) {
        AppendMd(md, "| {} | {} | {} | {} | not run | – |\n", p.condition, p.algo, p.metric,
                 p.value);
        continue;
      }
      const double mean = (*cell)["metrics"][p.metric]["mean"].get<double>();
      AppendMd(md, "| {} | {} | {} | {} | {} | {:+.1f} |\n", p.condition, p.algo, p.metric, p.value,
               MeanCi(*cell, p.metric), mean - p.value);
    }
    AppendMd(md, "\n");
  }

  // ---- agreement ----
  AppendMd(md, "## Agreement with the paper\n\n");
  AppendMd(md, "The paper: {}.\n\n", spec.paper_claim);
  std::vector<std::string> learned;
  for (const auto& a : spec.algorithms) {
    // The loop-guarded executions are variants of their algorithm, not baselines.
    if (IsLearned(a) && ModeOf(a).available && !ModeOf(a).loop_guard) learned.push_back(a);
  }
  if (learned.size() >= 2) {
    const std::string& proposed = learned.front();
    for (const std::string& metric : {spec.metrics.front()}) {
      const bool higher = HigherIsBetter(metric);
      AppendMd(md,
               "On {} ({} is better), {} against each baseline per condition (✓ better; "
               "'clear' where the 95 % intervals do not overlap):\n\n",
               metric, higher ? "higher" : "lower", proposed);
      int better = 0, worse = 0, total = 0;
      for (const Condition& cond : spec.conditions) {
        const json* p = FindCell(summary, cond.key, proposed);
        if (p == nullptr) continue;
        for (size_t b = 1; b < learned.size(); ++b) {
          const json* q = FindCell(summary, cond.key, learned[b]);
          if (q == nullptr) continue;
          const json& pm = (*p)["metrics"][metric];
          const json& qm = (*q)["metrics"][metric];
          const double d = pm["mean"].get<double>() - qm["mean"].get<double>();
          const bool tie = d == 0;
          const bool wins = higher ? d > 0 : d < 0;
          const bool clear = std::abs(d) > pm["ci95"].get<double>() + qm["ci95"].get<double>() &&
                             pm["n"].get<int>() > 1;
          ++total;
          better += wins ? 1 : 0;
          worse += !wins && !tie ? 1 : 0;
          AppendMd(md, "- {}: {} {} vs {} {} → {}\n", cond.label, proposed, MeanCi(*p, metric),
                   learned[b], MeanCi(*q, metric),
                   tie ? "= (tie)"
                       : std::string(wins ? "✓" : "✗") +
                             (clear ? " (clear)" : " (within the intervals)"));
        }
      }
      const char* verdict = total == 0                 ? "cannot test"
                            : better == total          ? "agrees with"
                            : worse == 0               ? "neither confirms nor contradicts (ties)"
                            : better == 0 && worse > 0 ? "contradicts"
                                                       : "only partly agrees with";
      AppendMd(md,
               "\n{} is better in {}, worse in {} of {} comparisons: the measurement {} the "
               "paper's ordering{}.\n\n",
               proposed, better, worse, total, verdict,
               ctx.quick ? " (a quick run: a few training episodes, so the learned policies are "
                           "barely trained and this says nothing about the paper)"
                         : "");
    }
  } else {
    AppendMd(md, "One learned algorithm only: the comparison is against the references below.\n\n");
  }
  AppendMd(md,
           "References: the greedy frontier planner (no learning) and the coverage lower bound "
           "(DESIGN.md §2; valid for any online policy) are in the table above; lb_gap is "
           "coverage time / lower bound − 1.\n\n");

  md += PairedMarkdown(summary.value("paired", json()));

  // ---- plots ----
  AppendMd(md, "## Plots\n\n");
  if (!ctx.plot_error.empty()) AppendMd(md, "Plots were not made: {}\n\n", ctx.plot_error);
  for (const auto& p : ctx.plots) AppendMd(md, "- [{}]({})\n", p, p);
  if (!ctx.plots.empty()) AppendMd(md, "\n");
  AppendMd(md,
           "Data: results.csv (one row per run × evaluation episode), summary.json, "
           "learning_curves.csv, coverage_curves.csv, paths/.\n");
  return md;
}

}  // namespace sert::experiments
