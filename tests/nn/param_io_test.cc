// Parameter files: round trip, PyTorch layout, metadata, and every mismatch as an InputError
// naming the file and the tensor (DESIGN.md §4).
#include "sert/nn/param_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "sert/core/error.h"
#include "sert/nn/mlp.h"

namespace sert::nn {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

// Files of a test go to a folder of their own, removed afterwards unless the test failed.
class ParamIo : public ::testing::Test {
 protected:
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  fs::path TempPath(const std::string& name) {
    fs::create_directories(dir_);
    return dir_ / name;
  }

 private:
  fs::path dir_ = fs::path(SERT_BINARY_DIR) / "test_tmp" /
                  ("nn_param_io_" + std::to_string(::getpid()) + "_" +
                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
};

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST_F(ParamIo, RoundTripRestoresValuesAndReturnsMetadata) {
  ParamStore a, b;
  Mlp na(a, "q", {6, 5, 3}, 2, 1);
  Mlp nb(b, "q", {6, 5, 3}, 2, 2);
  ASSERT_NE(a.Values(), b.Values());
  const fs::path path = TempPath("roundtrip.safetensors");
  SaveParams(path, a, {{"config_hash", "abc123"}, {"algorithm", "sert-dqn"}});
  const Metadata meta = LoadParams(path, b);
  EXPECT_EQ(a.Values(), b.Values());
  EXPECT_EQ(meta.at("config_hash"), "abc123");
  EXPECT_EQ(meta.at("algorithm"), "sert-dqn");
  EXPECT_EQ(meta.at("format_version"), kParamFormatVersion);
  const auto shapes = nlohmann::json::parse(meta.at("shapes"));
  EXPECT_EQ(shapes.at("q.0.weight"), nlohmann::json({5, 6}));
  EXPECT_EQ(shapes.at("q.1.bias"), nlohmann::json({3}));
}

TEST_F(ParamIo, WeightsAreRowMajorLikeTorch) {
  ParamStore store;
  Mlp net(store, "q", {4, 3}, 1, 5);
  const fs::path path = TempPath("layout.safetensors");
  SaveParams(path, store);
  const SafetensorsFile file = ReadSafetensors(path);
  const auto& w = file.tensors.at("q.0.weight");
  EXPECT_EQ(w.shape, (std::vector<int64_t>{3, 4}));
  const std::vector<float> values = w.ToF32();
  const auto weight = net.Layer(0).Weight();
  for (int o = 0; o < 3; ++o) {
    for (int i = 0; i < 4; ++i) EXPECT_EQ(values[o * 4 + i], weight(o, i));
  }
}

TEST_F(ParamIo, MismatchedShapeNamesTensorAndShapes) {
  ParamStore a, b;
  Mlp na(a, "q", {6, 5, 3}, 2, 1);
  Mlp nb(b, "q", {6, 7, 3}, 2, 1);
  const fs::path path = TempPath("shape.safetensors");
  SaveParams(path, a);
  const Vector before = b.Values();
  const std::string msg = ErrorOf([&] { LoadParams(path, b); });
  EXPECT_THAT(msg, AllOf(HasSubstr(path.string()), HasSubstr("'q.0.weight'"),
                         HasSubstr("shape [5, 6]"), HasSubstr("expected [7, 6]")));
  EXPECT_EQ(b.Values(), before);  // untouched
}

TEST_F(ParamIo, MissingAndUnexpectedTensors) {
  ParamStore small, big;
  Mlp ns(small, "q", {6, 3}, 2, 1);
  Mlp nb(big, "q", {6, 3, 3}, 2, 1);
  const fs::path path_small = TempPath("small.safetensors");
  const fs::path path_big = TempPath("big.safetensors");
  SaveParams(path_small, small);
  SaveParams(path_big, big);
  EXPECT_THAT(ErrorOf([&] { LoadParams(path_small, big); }),
              AllOf(HasSubstr("'q.1.weight'"), HasSubstr("missing")));
  EXPECT_THAT(ErrorOf([&] { LoadParams(path_big, small); }),
              AllOf(HasSubstr("unexpected tensor"), HasSubstr("'q.1.")));
}

TEST_F(ParamIo, FormatVersionIsChecked) {
  ParamStore store;
  Mlp net(store, "q", {2, 2}, 1, 1);
  SafetensorsFile file;
  AppendParams(store, false, "", file);
  const fs::path none = TempPath("noversion.safetensors");
  WriteSafetensors(none, file);
  EXPECT_THAT(ErrorOf([&] { LoadParams(none, store); }), HasSubstr("format_version"));
  file.metadata["format_version"] = "99";
  const fs::path wrong = TempPath("v99.safetensors");
  WriteSafetensors(wrong, file);
  EXPECT_THAT(ErrorOf([&] { LoadParams(wrong, store); }),
              AllOf(HasSubstr("'99'"), HasSubstr("expected '1'")));
}

TEST_F(ParamIo, WrongDtypeAndCorruptFile) {
  ParamStore store;
  Mlp net(store, "q", {2, 2}, 1, 1);
  const fs::path path = TempPath("dtype.safetensors");
  SaveParams(path, store);
  SafetensorsFile file = ReadSafetensors(path);
  file.tensors["q.0.bias"] = SafetensorsTensor::FromI32({2}, std::vector<int32_t>{1, 2});
  WriteSafetensors(path, file);
  EXPECT_THAT(ErrorOf([&] { LoadParams(path, store); }),
              AllOf(HasSubstr("'q.0.bias'"), HasSubstr("dtype I32, expected F32")));
  const fs::path missing = TempPath("does_not_exist.safetensors");
  EXPECT_THROW(LoadParams(missing, store), InputError);
}

}  // namespace
}  // namespace sert::nn
