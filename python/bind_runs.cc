// Bindings of trained runs and evaluation: sert._sert.RunPolicy (run_policy.h:
// the networks as numpy arrays, Q-values and greedy actions on observation arrays) and
// evaluate (evaluation.h: metrics.csv's columns as numpy arrays).
#include <pybind11/stl.h>

#include <cstring>
#include <optional>

#include "bindings.h"
#include "evaluation.h"
#include "run_policy.h"
#include "sert/core/config.h"
#include "sert/core/error.h"

namespace sert::py {

namespace {

using FloatArray = pyb::array_t<float, pyb::array::c_style | pyb::array::forcecast>;
using MaskArray = pyb::array_t<uint8_t, pyb::array::c_style | pyb::array::forcecast>;

// Rows of `obs` [..., obs_size] with their UAV slots: `uav` for a single observation, else
// the index along the second-to-last axis ([uavs, obs_size] or [envs, uavs, obs_size]).
struct Rows {
  pyb::ssize_t count = 0;
  pyb::ssize_t per_group = 1;  // rows per UAV group (the uav axis' length)
  std::vector<pyb::ssize_t> lead;
};

Rows CheckRows(const RunPolicy& p, const FloatArray& obs, const std::optional<int>& uav) {
  const pyb::ssize_t nd = obs.ndim();
  if (nd < 1 || nd > 3 || obs.shape(nd - 1) != p.obs_size()) {
    std::string shape;
    for (pyb::ssize_t k = 0; k < nd; ++k) shape += (k ? ", " : "") + std::to_string(obs.shape(k));
    ThrowInput("obs of shape ({}): expected (..., {}) (the run's {} observation)", shape,
               p.obs_size(), FrameName(p.obs().spec.frame));
  }
  Rows r;
  for (pyb::ssize_t k = 0; k + 1 < nd; ++k) r.lead.push_back(obs.shape(k));
  r.count = obs.size() / p.obs_size();
  if (nd == 1) {
    if (!uav) ThrowInput("a single observation needs uav= (its UAV slot)");
  } else {
    if (uav) ThrowInput("uav= is for a single observation; rows of obs are the UAV slots");
    r.per_group = obs.shape(nd - 2);
    if (r.per_group > p.num_uavs()) {
      ThrowInput("obs has {} UAV rows: the run's fleet has {}", r.per_group, p.num_uavs());
    }
  }
  return r;
}

int SlotOf(const Rows& r, pyb::ssize_t row, const std::optional<int>& uav) {
  return uav ? *uav : static_cast<int>(row % r.per_group);
}

pyb::object Act(RunPolicy& p, const FloatArray& obs, const std::optional<MaskArray>& mask,
                const std::optional<int>& uav) {
  const Rows r = CheckRows(p, obs, uav);
  if (mask && (mask->size() != r.count * 4 || mask->shape(mask->ndim() - 1) != 4)) {
    ThrowInput("action_mask must have obs's leading shape followed by 4 (one entry per move)");
  }
  std::vector<int32_t> out(static_cast<size_t>(r.count));
  for (pyb::ssize_t k = 0; k < r.count; ++k) {
    uint8_t bits = 0;
    if (mask) {
      for (int a = 0; a < 4; ++a) bits |= static_cast<uint8_t>((mask->data()[k * 4 + a] != 0) << a);
      if (bits == 0) ThrowInput("action_mask row {} allows no move", k);
    }
    out[static_cast<size_t>(k)] = p.Act(obs.data() + k * p.obs_size(), SlotOf(r, k, uav), bits);
  }
  if (obs.ndim() == 1) return pyb::int_(out[0]);
  pyb::array_t<int32_t> a(r.lead);
  std::memcpy(a.mutable_data(), out.data(), out.size() * sizeof(int32_t));
  return a;
}

pyb::array_t<float> QValues(RunPolicy& p, const FloatArray& obs, const std::optional<int>& uav) {
  const Rows r = CheckRows(p, obs, uav);
  std::vector<pyb::ssize_t> shape = r.lead;
  shape.push_back(4);
  pyb::array_t<float> out(shape);
  for (pyb::ssize_t k = 0; k < r.count; ++k) {
    const auto q = p.QValues(obs.data() + k * p.obs_size(), SlotOf(r, k, uav));
    std::memcpy(out.mutable_data() + k * 4, q.data(), sizeof(float) * 4);
  }
  return out;
}

pyb::dict Networks(const RunPolicy& p) {
  pyb::dict out;
  for (const auto& [name, t] : p.model().tensors) {
    if (t.dtype != DType::kF32) continue;
    std::vector<pyb::ssize_t> shape(t.shape.begin(), t.shape.end());
    pyb::array_t<float> a(shape);
    std::memcpy(a.mutable_data(), t.data.data(), t.data.size());
    out[pyb::str(name)] = std::move(a);
  }
  return out;
}

}  // namespace

void BindRuns(pyb::module_& m) {
  pyb::class_<RunPolicy>(m, "RunPolicy")
      .def(pyb::init<const std::string&, int>(), pyb::arg("run"), pyb::arg("fleet") = 0)
      .def_property_readonly("run_dir", &RunPolicy::run_dir)
      .def_property_readonly("algo", [](const RunPolicy& p) { return p.config().learner.algo; })
      .def_property_readonly("obs", &RunPolicy::obs)
      .def_property_readonly("obs_size", &RunPolicy::obs_size)
      .def_property_readonly("num_uavs", &RunPolicy::num_uavs)
      .def_property_readonly("shared_network", &RunPolicy::shared)
      .def_property_readonly("safe_moves", &RunPolicy::safe_moves)
      .def_property_readonly("config_toml",
                             [](const RunPolicy& p) { return config::ToToml(p.config()); })
      .def_property_readonly("metadata", [](const RunPolicy& p) { return p.model().metadata; })
      .def("networks", &Networks)
      .def("act", &Act, pyb::arg("obs"), pyb::arg("action_mask") = std::nullopt,
           pyb::arg("uav") = std::nullopt)
      .def("q_values", &QValues, pyb::arg("obs"), pyb::arg("uav") = std::nullopt);

  m.def(
      "evaluate",
      [](const std::string& planner, const std::string& run, const std::string& algo,
         const std::string& preset, const std::string& scenario,
         const std::vector<std::string>& overrides, int episodes, uint64_t seed, bool loop_guard,
         int lookahead, std::optional<double> move_prior) {
        EvaluateRequest req;
        req.planner = planner;
        req.run = run;
        req.algo = algo;
        req.preset = preset;
        req.scenario_file = scenario;
        req.overrides = overrides;
        req.episodes = episodes;
        req.seed = seed;
        req.loop_guard = loop_guard;
        req.lookahead = lookahead;
        req.move_prior = move_prior;
        MetricsColumns cols;
        {
          pyb::gil_scoped_release release;
          cols = Evaluate(req);
        }
        pyb::dict out;
        out["episode"] = pyb::array_t<int64_t>(static_cast<pyb::ssize_t>(cols.episode.size()),
                                               cols.episode.data());
        out["seed"] =
            pyb::array_t<uint64_t>(static_cast<pyb::ssize_t>(cols.seed.size()), cols.seed.data());
        for (size_t c = 0; c < cols.names.size(); ++c) {
          out[pyb::str(cols.names[c])] = pyb::array_t<double>(
              static_cast<pyb::ssize_t>(cols.values[c].size()), cols.values[c].data());
        }
        return out;
      },
      pyb::arg("planner"), pyb::arg("run"), pyb::arg("algo"), pyb::arg("preset"),
      pyb::arg("scenario"), pyb::arg("overrides"), pyb::arg("episodes"), pyb::arg("seed"),
      pyb::arg("loop_guard") = false, pyb::arg("lookahead") = 0,
      pyb::arg("move_prior") = std::nullopt);
}

}  // namespace sert::py
