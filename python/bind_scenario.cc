// Bindings of scenarios and observation options: sert._sert.Scenario (a validated
// world from a preset or TOML file with overrides, scenario_source.h), ObsOptions, and the
// names of the presets and planners.
#include <pybind11/stl.h>

#include <string>

#include "bindings.h"
#include "core_env.h"
#include "scenario_source.h"
#include "sert/core/config.h"
#include "sert/planners/planner.h"
#include "sert/world/presets.h"

namespace sert::py {

void BindScenario(pyb::module_& m) {
  pyb::class_<Scenario, std::shared_ptr<Scenario>>(m, "Scenario")
      .def_property_readonly("name", [](const Scenario& s) { return s.name; })
      .def_property_readonly("rows", [](const Scenario& s) { return s.world->rows(); })
      .def_property_readonly("cols", [](const Scenario& s) { return s.world->cols(); })
      .def_property_readonly("num_uavs", [](const Scenario& s) { return s.world->num_uavs(); })
      .def_property_readonly("dt_s", [](const Scenario& s) { return s.world->dt_s(); })
      .def_property_readonly("max_steps", [](const Scenario& s) { return s.world->max_steps(); })
      .def_property_readonly("config_toml",
                             [](const Scenario& s) { return config::ToToml(s.config); });
  m.def(
      "load_scenario",
      [](const std::string& preset, const std::string& scenario,
         const std::vector<std::string>& overrides) {
        return std::make_shared<Scenario>(LoadScenario(preset, scenario, overrides));
      },
      pyb::arg("preset"), pyb::arg("scenario"), pyb::arg("overrides"));
  m.def(
      "load_run_scenario",
      [](const std::string& run, const std::vector<std::string>& overrides) {
        return std::make_shared<Scenario>(LoadRunScenario(run, overrides));
      },
      pyb::arg("run"), pyb::arg("overrides"));
  m.def("preset_names", [] {
    std::vector<std::string> names;
    for (const auto& p : world::ScenarioPresets()) names.emplace_back(p.name);
    return names;
  });
  m.def("planner_names", [] { return planners::PlannerNames(); });

  pyb::class_<ObsOptions>(m, "ObsOptions")
      .def(pyb::init(&ParseObsOptions), pyb::arg("frame") = "absolute", pyb::arg("kind") = "local",
           pyb::arg("window_radius") = 4, pyb::arg("coarse_block") = 3,
           pyb::arg("coarse_radius") = 4, pyb::arg("idle_input") = false)
      .def_property_readonly("frame", [](const ObsOptions& o) { return FrameName(o.spec.frame); })
      .def_property_readonly("kind",
                             [](const ObsOptions& o) {
                               return o.kind == world::ObsKind::kLocal ? "local" : "local-only";
                             })
      .def_property_readonly("window_radius",
                             [](const ObsOptions& o) { return o.spec.window_radius; })
      .def_property_readonly("coarse_block",
                             [](const ObsOptions& o) { return o.spec.coarse_block; })
      .def_property_readonly("coarse_radius",
                             [](const ObsOptions& o) { return o.spec.coarse_radius; })
      .def_property_readonly("idle_input", [](const ObsOptions& o) { return o.spec.idle_input; });
}

}  // namespace sert::py
