// ParamStore layout, groups and the target-network updates (DESIGN.md §4, paper §4.1.4).
#include "sert/nn/params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace sert::nn {
namespace {

TEST(ParamStore, LaysTensorsOutAlignedInOneBuffer) {
  ParamStore store;
  const size_t w = store.AddMatrix("w", 3, 5);
  const size_t b = store.AddVector("b", 3);
  EXPECT_EQ(w, 0u);
  EXPECT_EQ(b, 16u);  // 15 floats rounded up to a 16-float line
  EXPECT_EQ(store.Size(), 19u);
  EXPECT_EQ(store.Grads().size(), 19);
  EXPECT_TRUE(store.Values().isZero());
  store.ValueMatrix(w, 3, 5)(2, 4) = 7.0f;  // column-major: offset 4·3 + 2
  EXPECT_EQ(store.Values()(14), 7.0f);
  EXPECT_EQ(store.Find("b")->offset, 16u);
  EXPECT_EQ(store.Find("b")->size, 3u);
  EXPECT_EQ(store.Find("nope"), nullptr);
}

TEST(ParamStore, RejectsDuplicateNamesAndOverlappingGroups) {
  ParamStore store;
  store.AddVector("a", 4);
  EXPECT_THROW(store.AddVector("a", 4), std::logic_error);
  store.AddVector("c", 4);
  store.AddGroup("g1", 0, 4);
  EXPECT_THROW(store.AddGroup("g2", 2, 8), std::logic_error);
  EXPECT_THROW(store.AddGroup("g1", 16, 20), std::logic_error);
  store.AddGroup("g2", 16, 20);
  EXPECT_EQ(store.FindGroup("g2")->begin, 16u);
}

TEST(ParamStore, ZeroGradClearsOnlyGradients) {
  ParamStore store;
  store.AddVector("a", 5);
  store.Values().setConstant(2.0f);
  store.Grads().setConstant(3.0f);
  store.ZeroGrad();
  EXPECT_TRUE(store.Grads().isZero());
  EXPECT_EQ(store.Values()(4), 2.0f);
}

void MakePair(ParamStore& online, ParamStore& target) {
  for (ParamStore* s : {&online, &target}) {
    s->AddMatrix("w", 2, 3);
    s->AddVector("b", 2);
  }
  for (Eigen::Index k = 0; k < online.Values().size(); ++k) {
    online.Values()(k) = static_cast<float>(k);
    target.Values()(k) = 100.0f - static_cast<float>(k);
  }
}

TEST(TargetUpdate, SoftUpdateMixesFlatVectors) {
  ParamStore online, target;
  MakePair(online, target);
  const Vector before = target.Values();
  SoftUpdate(online, target, 0.01f);
  for (Eigen::Index k = 0; k < before.size(); ++k) {
    const float want = 0.01f * online.Values()(k) + 0.99f * before(k);
    EXPECT_FLOAT_EQ(target.Values()(k), want);
  }
  EXPECT_EQ(online.Values()(3), 3.0f);  // the online network is untouched
}

TEST(TargetUpdate, TauZeroKeepsTauOneCopiesExactly) {
  ParamStore online, target;
  MakePair(online, target);
  const Vector before = target.Values();
  SoftUpdate(online, target, 0.0f);
  EXPECT_EQ(target.Values(), before);
  target.Values()(1) = std::numeric_limits<float>::quiet_NaN();  // a diverged target
  SoftUpdate(online, target, 1.0f);
  EXPECT_EQ(target.Values(), online.Values());
}

TEST(TargetUpdate, HardUpdateCopiesAndRepeatedSoftUpdatesConverge) {
  ParamStore online, target;
  MakePair(online, target);
  for (int k = 0; k < 2000; ++k) SoftUpdate(online, target, 0.01f);
  // 0.99^2000 · 100 ≈ 2e-7 in exact arithmetic; in float a step τ·gap below half an ulp of
  // the value (about 1e-6 at 18) stalls, at a gap of about 1e-4.
  EXPECT_LT((target.Values() - online.Values()).cwiseAbs().maxCoeff(), 1e-3f);
  ParamStore t2;
  t2.AddMatrix("w", 2, 3);
  t2.AddVector("b", 2);
  HardUpdate(online, t2);
  EXPECT_EQ(t2.Values(), online.Values());
}

TEST(TargetUpdate, RejectsDifferentLayouts) {
  ParamStore a, b;
  a.AddMatrix("w", 2, 3);
  b.AddMatrix("w", 3, 2);
  EXPECT_FALSE(a.SameLayout(b));
  EXPECT_THROW(SoftUpdate(a, b, 0.5f), std::logic_error);
}

TEST(CloneStore, CopiesLayoutGroupsAndValuesIntoAStoreOfItsOwn) {
  ParamStore source;
  const size_t w = source.AddMatrix("w", 3, 5);
  source.AddVector("b", 3);
  source.AddGroup("hidden", 0, w + 15);
  source.AddGroup("output", 16, source.Size());
  for (Eigen::Index i = 0; i < source.Values().size(); ++i) source.Values()(i) = 0.5f * i;
  ParamStore copy;
  CloneStore(source, copy);
  EXPECT_TRUE(copy.SameLayout(source));
  EXPECT_EQ(copy.Values(), source.Values());
  ASSERT_EQ(copy.Groups().size(), 2u);
  EXPECT_EQ(copy.FindGroup("output")->begin, 16u);
  EXPECT_EQ(copy.FindGroup("output")->end, source.Size());
  source.Values()(0) = -1.0f;  // the copy does not follow its source
  EXPECT_EQ(copy.Values()(0), 0.0f);
  ParamStore used;
  used.AddVector("x", 2);
  EXPECT_THROW(CloneStore(source, used), std::logic_error);  // only into an empty store
}

}  // namespace
}  // namespace sert::nn
