// The hand-written networks against PyTorch (DESIGN.md §4): the same initial weights and batch
// go to tests/nn/torch_oracle.py (Debian's python3-torch, float32, one thread), which computes
// the loss, the gradients and 10 Adam steps. Covered: the primary DQN step (MLP in → 128 → 64
// → 4, MSE on the taken actions, on the sparse and the dense first-layer path), the SERT mixer
// with its two learning-rate groups, and QMIX. A missing /usr/bin/python3 or torch fails the
// test: it must not pass silently.
//
// Tolerances, for any correct BLAS (reference, OpenBLAS, threaded or not) and core count:
// - losses and gradients are sums of products whose order the BLAS chooses: 1e-5 relative
//   (plus 1e-5 of the tensor's largest entry for the cancellations of near-zero sums).
// - parameters after the Adam steps: Adam moves an entry by lr · m̂/(√v̂ + ε), and |m̂/√v̂| is
//   about 1 whatever the gradient's size, so an entry whose gradient is within rounding of zero
//   (a dead ReLU's bias, a cancelling sum) can move by ±lr on one side and not, or the other
//   way, on the other: a last-bit difference becomes up to 2·lr per step. Such entries are
//   rare; every other entry must agree to 1e-5 relative + 1e-6 absolute. So: at most 1 in 1000
//   entries (at least 1) may exceed that, and none may differ by more than the bound
//   2 · steps · lr · kAdamRatioBound, the most two Adam runs from one start can drift apart.
//   kAdamRatioBound bounds |m̂_t / √v̂_t| for β1 = 0.9, β2 = 0.999, t ≤ 10 over any gradient
//   sequence (Cauchy–Schwarz on the two moving averages gives 1.1; 1.5 leaves a margin).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>

#include "sert/core/safetensors.h"
#include "sert/nn/adam.h"
#include "sert/nn/loss.h"
#include "sert/nn/mixers.h"
#include "sert/nn/mlp.h"
#include "sert/nn/param_io.h"
#include "test_util.h"

namespace sert::nn {
namespace {

namespace fs = std::filesystem;
using testutil::RandomMatrix;
using testutil::RandomPlanes;

constexpr int kSteps = 10;
constexpr int kBatch = 64;
constexpr const char* kPython = "/usr/bin/python3";
constexpr double kAdamRatioBound = 1.5;

fs::path TempDir() {
  const fs::path dir = fs::path(SERT_BINARY_DIR) / "test_tmp" /
                       ("nn_torch_" + std::to_string(::getpid()) + "_" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(dir);
  return dir;
}

// The exchanged files stay behind only when a test failed, for a look at them.
class TorchCrossCheck : public ::testing::Test {
 protected:
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(TempDir());
  }
};

// Runs the oracle on `in`; fails the test (and returns nothing) when it cannot.
std::optional<SafetensorsFile> RunOracle(const std::string& name, const SafetensorsFile& in) {
  if (!fs::exists(kPython)) {
    ADD_FAILURE() << kPython << " is missing: the PyTorch cross-check needs Debian's python3 "
                  << "with python3-torch";
    return std::nullopt;
  }
  const fs::path in_path = TempDir() / (name + "_in.safetensors");
  const fs::path out_path = TempDir() / (name + "_out.safetensors");
  WriteSafetensors(in_path, in);
  const std::string command = std::string(kPython) + " '" + SERT_SOURCE_DIR +
                              "/tests/nn/torch_oracle.py' '" + in_path.string() + "' '" +
                              out_path.string() + "' 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "cannot run " << command;
    return std::nullopt;
  }
  std::string output;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = ::pclose(pipe);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    ADD_FAILURE() << "the PyTorch oracle failed (status " << status << "): " << command << "\n"
                  << output;
    return std::nullopt;
  }
  return ReadSafetensors(out_path);
}

// |ours − torch| ≤ rtol·|torch| + atol_scale·max|torch| + atol elementwise.
void ExpectClose(const std::string& what, const std::vector<float>& ours,
                 const std::vector<float>& theirs, double rtol = 1e-5, double atol_scale = 1e-5,
                 double atol = 1e-7) {
  ASSERT_EQ(ours.size(), theirs.size()) << what;
  double scale = 0.0;
  for (const float t : theirs) scale = std::max(scale, std::abs(double(t)));
  int bad = 0;
  double worst = 0.0;
  size_t worst_i = 0;
  for (size_t i = 0; i < ours.size(); ++i) {
    const double err = std::abs(double(ours[i]) - theirs[i]);
    const double tol = rtol * std::abs(double(theirs[i])) + atol_scale * scale + atol;
    if (err > tol) ++bad;
    if (err / tol > worst) {
      worst = err / tol;
      worst_i = i;
    }
  }
  EXPECT_EQ(bad, 0) << what << ": " << bad << " of " << ours.size() << " entries differ; worst ["
                    << worst_i << "] ours " << ours[worst_i] << " torch " << theirs[worst_i];
}

// Post-Adam parameters (see the tolerances at the top): all but a few entries as ExpectClose
// with rtol 1e-5, atol 1e-6; the few within the drift bound of Adam with learning rate `lr`.
void ExpectCloseAfterAdam(const std::string& what, const std::vector<float>& ours,
                          const std::vector<float>& theirs, double max_lr) {
  ASSERT_EQ(ours.size(), theirs.size()) << what;
  const double bound = 2.0 * kSteps * max_lr * kAdamRatioBound;
  const size_t allowed = std::max<size_t>(1, ours.size() / 1000);
  size_t loose = 0;
  size_t beyond = 0;
  double worst = 0.0;
  size_t worst_i = 0;
  for (size_t i = 0; i < ours.size(); ++i) {
    const double err = std::abs(double(ours[i]) - theirs[i]);
    const double tight = 1e-5 * std::abs(double(theirs[i])) + 1e-6;
    if (err > tight) ++loose;
    if (err > bound + tight) ++beyond;
    if (err > worst) {
      worst = err;
      worst_i = i;
    }
  }
  EXPECT_LE(loose, allowed) << what << ": " << loose << " of " << ours.size()
                            << " entries differ by more than 1e-5 relative + 1e-6; worst ["
                            << worst_i << "] ours " << ours[worst_i] << " torch "
                            << theirs[worst_i];
  EXPECT_EQ(beyond, 0u) << what << ": " << beyond << " entries differ by more than Adam's drift "
                        << "bound " << bound << "; worst [" << worst_i << "] ours " << ours[worst_i]
                        << " torch " << theirs[worst_i];
}

// The store's tensors (values or gradients) in PyTorch's layout, by name.
std::map<std::string, std::vector<float>> Tensors(const ParamStore& store, bool grads) {
  SafetensorsFile f;
  AppendParams(store, grads, "", f);
  std::map<std::string, std::vector<float>> out;
  for (const auto& [name, t] : f.tensors) out[name] = t.ToF32();
  return out;
}

// Compares the oracle's loss curve, initial gradients and final parameters with ours.
// `max_lr`: the largest learning rate of any parameter group.
void CompareWithOracle(const SafetensorsFile& oracle, const std::vector<float>& losses,
                       const std::map<std::string, std::vector<float>>& grads,
                       const ParamStore& final_store, double max_lr) {
  ExpectClose("loss", losses, oracle.tensors.at("loss").ToF32(), 1e-5, 0.0, 1e-9);
  for (const auto& [name, g] : grads) {
    const auto it = oracle.tensors.find("grad." + name);
    ASSERT_NE(it, oracle.tensors.end()) << name;
    ExpectClose("grad " + name, g, it->second.ToF32());
  }
  for (const auto& [name, p] : Tensors(final_store, false)) {
    // Parameters are O(0.1); 1e-6 absolute is 1e-5 of a typical weight.
    ExpectCloseAfterAdam("final " + name, p, oracle.tensors.at("final." + name).ToF32(), max_lr);
  }
}

// A [rows, B] column-major batch is, byte for byte, PyTorch's [B, rows] row-major tensor.
SafetensorsTensor BatchTensor(const Matrix& m) {
  return SafetensorsTensor::FromF32({m.cols(), m.rows()}, {m.data(), size_t(m.size())});
}

void CheckPrimaryStep(int in, SparseInput sparse) {
  ParamStore store;
  Mlp q(store, "q", {in, 128, 64, 4}, kBatch, 17, {.sparse_input = sparse});
  Rng rng(18);
  const Matrix x = RandomPlanes(in, kBatch, 0.1, rng);
  std::vector<int32_t> actions(kBatch);
  std::vector<float> target(kBatch);
  for (int b = 0; b < kBatch; ++b) {
    actions[b] = static_cast<int32_t>(rng.UniformInt(4));
    target[b] = 2.0f * rng.UniformFloat() - 1.0f;
  }

  SafetensorsFile request;
  request.metadata = {
      {"case", "dqn"}, {"prefix", "q"}, {"lr", "0.0005"}, {"steps", std::to_string(kSteps)}};
  AppendParams(store, false, "param.", request);
  request.tensors["x"] = BatchTensor(x);
  request.tensors["actions"] = SafetensorsTensor::FromI32({kBatch}, actions);
  request.tensors["target"] = SafetensorsTensor::FromF32({kBatch}, target);
  const auto oracle = RunOracle("dqn" + std::to_string(in), request);
  ASSERT_TRUE(oracle.has_value());

  Adam adam(store, {.lr = 5e-4f});
  std::vector<float> losses, taken(kBatch), dq(kBatch);
  std::map<std::string, std::vector<float>> grads;
  Matrix d_out(4, kBatch);
  for (int step = 0; step < kSteps; ++step) {
    store.ZeroGrad();
    GatherActions(q.Forward(x), actions, taken);
    losses.push_back(MseLoss(taken, target, dq));
    ScatterActions(dq, actions, d_out);
    q.Backward(d_out);
    if (step == 0) grads = Tensors(store, true);
    adam.Step();
  }
  EXPECT_EQ(q.Layer(0).LastForwardSparse(), sparse != SparseInput::kOff);
  CompareWithOracle(*oracle, losses, grads, store, 5e-4);
}

TEST_F(TorchCrossCheck, PrimaryDqnStepSparsePath) { CheckPrimaryStep(125, SparseInput::kAuto); }
TEST_F(TorchCrossCheck, PrimaryDqnStepDensePath) { CheckPrimaryStep(125, SparseInput::kOff); }
TEST_F(TorchCrossCheck, PrimaryDqnStepLargeGrid) { CheckPrimaryStep(1125, SparseInput::kAuto); }

// Mixer cases: fixed agent values qs and a target for Q_tot; MSE; the gradient with respect
// to qs is compared too.
void CheckMixer(const std::string& name, Mixer& mixer, ParamStore& store,
                std::map<std::string, std::string> metadata, AdamOptions adam_options,
                double max_lr) {
  const int n = mixer.NumAgents();
  const int s = mixer.StateSize();
  Rng rng(33);
  const Matrix qs = RandomMatrix(n, kBatch, rng, 2.0f);
  Matrix state = RandomPlanes(s, kBatch, 0.15, rng);
  state.bottomRows(1).setConstant(0.6f);  // fraction of endurance left
  std::vector<float> target(kBatch);
  for (float& t : target) t = 3.0f * rng.UniformFloat() - 1.0f;

  SafetensorsFile request;
  request.metadata = std::move(metadata);
  request.metadata["prefix"] = "mix";
  request.metadata["steps"] = std::to_string(kSteps);
  AppendParams(store, false, "param.", request);
  request.tensors["qs"] = BatchTensor(qs);
  request.tensors["state"] = BatchTensor(state);
  request.tensors["target"] = SafetensorsTensor::FromF32({kBatch}, target);
  const auto oracle = RunOracle(name, request);
  ASSERT_TRUE(oracle.has_value());

  Adam adam(store, std::move(adam_options));
  std::vector<float> losses, dq(kBatch);
  std::map<std::string, std::vector<float>> grads;
  for (int step = 0; step < kSteps; ++step) {
    store.ZeroGrad();
    const ConstMatrixMap qtot = mixer.Forward(qs, state);
    losses.push_back(MseLoss({qtot.data(), size_t(kBatch)}, target, dq));
    const Matrix dqs = mixer.Backward(ConstMatrixMap(dq.data(), 1, kBatch));
    if (step == 0) {
      grads = Tensors(store, true);
      ExpectClose("grad qs", {dqs.data(), dqs.data() + dqs.size()},
                  oracle->tensors.at("grad.qs").ToF32());
    }
    adam.Step();
  }
  CompareWithOracle(*oracle, losses, grads, store, max_lr);
}

TEST_F(TorchCrossCheck, SertMixerWithTwoLearningRates) {
  const int n = 3, s = (n + 2) * 25 + 1;  // N position planes, covered, obstacles, time
  ParamStore store;
  SertMixer mixer(store, "mix", n, s, kBatch, 44);
  CheckMixer("sert", mixer, store,
             {{"case", "sert"}, {"lr_hidden", "0.0003"}, {"lr_output", "0.0008"}},
             {.group_lr = mixer.GroupLearningRates(3e-4f, 8e-4f)}, 8e-4);
}

// Per-UAV weights over a summary-like state: 3·4² blocks, 3 slots of 3, 2 scalars.
TEST_F(TorchCrossCheck, SertMixerWithPerAgentWeights) {
  const int n = 3, head = 48, p = 3, s = head + n * p + 2;
  ParamStore store;
  SertMixer mixer(store, "mix", n, s, kBatch, 46, {.per_agent_offset = head, .per_agent_width = p});
  CheckMixer("sert_per_agent", mixer, store,
             {{"case", "sert_per_agent"},
              {"lr_hidden", "0.0003"},
              {"lr_output", "0.0008"},
              {"head", std::to_string(head)},
              {"width", std::to_string(p)}},
             {.group_lr = mixer.GroupLearningRates(3e-4f, 8e-4f)}, 8e-4);
}

TEST_F(TorchCrossCheck, QmixMixer) {
  const int n = 3, s = (n + 2) * 25 + 1;
  ParamStore store;
  QmixMixer mixer(store, "mix", n, s, kBatch, 45, /*embed=*/32);
  CheckMixer("qmix", mixer, store, {{"case", "qmix"}, {"embed", "32"}, {"lr", "0.0005"}},
             {.lr = 5e-4f}, 5e-4);
}

}  // namespace
}  // namespace sert::nn
