// The planners on generated layouts (beyond the paper; world/map_generators.h): greedy,
// boustrophedon and the two rollout planners on every layout family at three grid sizes, the
// evidence for which teacher to learn from where the free-space assumption fails.
#include <fmt/format.h>

#include <string_view>

#include "sert/experiments/spec_parts.h"

namespace sert::experiments::spec_parts {

std::vector<ExperimentSpec> LayoutSpecs() {
  std::vector<ExperimentSpec> specs;
  {
    ExperimentSpec s;
    s.name = "layouts";
    s.title = "The planners on generated layouts: rooms, offices, shelves, blocks and caves";
    s.paper_section = "";  // not in the paper
    s.description =
        "Five UAVs on square grids of 15, 25 and 40 cells a side, a fresh layout every episode "
        "(map.generator at density 0.25) or the open grid with five random obstacles; an "
        "endurance no mission reaches (40000 s), so that every planner finishes. Planners only: "
        "nothing is trained (not in the paper).";
    s.overrides = {"fleet.uavs=5", "fleet.endurance_s=40000"};
    double x = 0;
    for (int side : {15, 25, 40}) {
      for (const char* family : {"open", "rooms", "offices", "shelves", "blocks", "caves"}) {
        Condition c;
        c.key = fmt::format("{}{}", family, side);
        c.label = fmt::format("{} {} × {}", family, side, side);
        c.panel = fmt::format("size{}", side);
        c.x = x++;
        c.overrides = {Area(side * 200), AreaH(side * 200)};
        if (std::string_view(family) == "open") {
          c.overrides.push_back("map.obstacles=5");
        } else {
          c.overrides.push_back(fmt::format("map.generator=\"{}\"", family));
          c.overrides.push_back("map.generator_density=0.25");
          c.overrides.push_back("map.obstacles=0");
        }
        s.conditions.push_back(c);
      }
    }
    for (int side : {15, 25, 40}) {
      s.axes.push_back(
          {fmt::format("size{}", side), fmt::format("layout, {} × {}", side, side), ""});
      s.plots.push_back(Plot{fmt::format("completion_time_{}", side), "bar",
                             fmt::format("size{}", side), "coverage_time_s",
                             fmt::format("Task completion time, {} × {} cells", side, side)});
    }
    // The first planner is compared with each other one, episode by episode.
    s.algorithms = {"rollout-latency", "rollout", "greedy", "boustrophedon"};
    s.metrics = {"coverage_time_s", "overlap_cells", "success", "lb_s"};
    s.paper_claim = "(not in the paper)";
    s.full = Full(5, 0);  // nothing to train
    s.full.eval_episodes = 10;
    s.quick = Quick({"rooms15", "shelves15"}, {Area(1400), AreaH(1400), "fleet.uavs=3"});
    specs.push_back(s);
  }
  return specs;
}

}  // namespace sert::experiments::spec_parts
