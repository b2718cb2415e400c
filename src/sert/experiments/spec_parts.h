// The pieces the paper's experiment specs are built from (specs.h; DESIGN.md §6): the full and
// quick sizes, the conditions of a fleet size, an obstacle count and an area, and a metric's
// plot. specs.cc builds the learning experiments (paper §5.2-5.6) from them, fault_specs.cc the
// fault experiments (§5.7). Internal to experiments/.
#pragma once

#include <string>
#include <vector>

#include "sert/experiments/spec.h"

namespace sert::experiments::spec_parts {

// Training in the paper: 3000 episodes (§5.1), Fig. 3 averaged "after 2000 episodes".
inline constexpr int kPaperEpisodes = 3000;
inline constexpr int kEvalEpisodes = 100;
// Training on 15 × 15 with five UAVs: as `sert train --preset paper-large`.
inline constexpr int kLargeEpisodes = 300;
// Quick sizes: a few training episodes, a few evaluation episodes, two seeds (so that a
// confidence interval exists): the whole pipeline, not a result, sized for make test's budget.
inline constexpr int kQuickEpisodes = 5;
inline constexpr int kQuickEval = 3;
inline constexpr int kQuickSeeds = 2;

// The full size: `seeds` seeds of `episodes` training episodes, kEvalEpisodes evaluations.
Size Full(int seeds = 5, int episodes = kPaperEpisodes);
// The quick size over `conditions` (all when empty), with `overrides` on every run.
Size Quick(std::vector<std::string> conditions = {}, std::vector<std::string> overrides = {});

// The overrides of the area's width and height in metres.
std::string Area(int metres);
std::string AreaH(int metres);
// A condition of `n` UAVs, of `n` random obstacles, of a square area of `metres` with `uavs`
// UAVs, on the plot panel `panel`.
Condition Uavs(int n, const std::string& panel = "fleet");
Condition Obstacles(int n, const std::string& panel = "obstacles");
Condition AreaSide(int metres, int uavs, const std::string& panel = "area");
// A plot of `metric` against the x of `panel`'s conditions.
Plot MetricPlot(const std::string& file, const std::string& panel, const std::string& metric,
                const std::string& title);

// The experiments of §5.7 (fault_specs.cc), in the order PaperSpecs lists them.
std::vector<ExperimentSpec> FaultSpecs();
// The planners on generated layouts (layout_specs.cc), after them.
std::vector<ExperimentSpec> LayoutSpecs();

}  // namespace sert::experiments::spec_parts
