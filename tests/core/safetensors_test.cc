// safetensors reading and writing: round trips, the byte layout of the format, and every
// kind of corruption as an InputError naming the file (never a crash: the sanitizer build
// runs these too).
#include "sert/core/safetensors.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <optional>

#include "sert/core/error.h"
#include "sert/core/rng.h"

namespace sert {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

SafetensorsFile Sample() {
  SafetensorsFile f;
  f.metadata = {{"format_version", "1"}, {"note", "hello \"world\""}};
  f.tensors["w"] = SafetensorsTensor::FromF32({2, 3}, std::vector<float>{1, 2, 3, 4, 5, 6});
  f.tensors["b"] = SafetensorsTensor::FromF32({3}, std::vector<float>{-1.5f, 0, 1e30f});
  f.tensors["actions"] = SafetensorsTensor::FromI32({4}, std::vector<int32_t>{0, 3, -1, 7});
  f.tensors["scalar"] = SafetensorsTensor::FromF32({}, std::vector<float>{42});
  f.tensors["empty"] = SafetensorsTensor::FromF32({0, 5}, std::vector<float>{});
  return f;
}

std::string ErrorOf(std::string_view bytes) {
  try {
    ParseSafetensors(bytes, "test.safetensors");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

// A file from a header text and data bytes, as a foreign writer could produce it.
std::string Raw(const std::string& header, const std::string& data,
                std::optional<uint64_t> length = std::nullopt) {
  const uint64_t n = length.value_or(header.size());
  std::string out;
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
  return out + header + data;
}

TEST(Safetensors, RoundTripKeepsTensorsAndMetadata) {
  const SafetensorsFile f = Sample();
  const SafetensorsFile g = ParseSafetensors(SerializeSafetensors(f), "mem");
  EXPECT_EQ(g.metadata, f.metadata);
  ASSERT_EQ(g.tensors.size(), f.tensors.size());
  for (const auto& [name, t] : f.tensors) {
    const auto& u = g.tensors.at(name);
    EXPECT_EQ(u.dtype, t.dtype) << name;
    EXPECT_EQ(u.shape, t.shape) << name;
    EXPECT_EQ(u.data, t.data) << name;
  }
  EXPECT_EQ(g.tensors.at("w").ToF32(), (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(g.tensors.at("actions").ToI32(), (std::vector<int32_t>{0, 3, -1, 7}));
  EXPECT_EQ(g.tensors.at("scalar").NumElements(), 1);
  EXPECT_EQ(g.tensors.at("empty").NumElements(), 0);
}

TEST(Safetensors, ByteLayoutFollowsTheFormat) {
  SafetensorsFile f;
  f.tensors["x"] = SafetensorsTensor::FromF32({2}, std::vector<float>{1.0f, -2.0f});
  const std::string bytes = SerializeSafetensors(f);
  uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= uint64_t(static_cast<unsigned char>(bytes[i])) << (8 * i);
  EXPECT_EQ((8 + n) % 8, 0u);  // data aligned to 8 bytes
  const std::string header = bytes.substr(8, n);
  EXPECT_THAT(header, HasSubstr(R"("x":{"dtype":"F32","shape":[2],"data_offsets":[0,8]})"));
  EXPECT_EQ(bytes.size(), 8 + n + 8);
  // 1.0f little-endian.
  EXPECT_EQ(bytes.substr(8 + n, 4), std::string("\x00\x00\x80\x3f", 4));
}

TEST(Safetensors, FileRoundTripAndMissingFile) {
  const fs::path dir =
      fs::path(SERT_BINARY_DIR) / "test_tmp" / ("core_safetensors_" + std::to_string(::getpid()));
  const fs::path path = dir / "sample.safetensors";
  WriteSafetensors(path, Sample());
  EXPECT_EQ(ReadSafetensors(path).tensors.at("b").ToF32()[2], 1e30f);
  EXPECT_THROW(ReadSafetensors(dir / "missing.safetensors"), InputError);
  fs::remove_all(dir);
}

TEST(Safetensors, EveryTruncationIsAnInputError) {
  const std::string bytes = SerializeSafetensors(Sample());
  for (size_t len = 0; len < bytes.size(); ++len) {
    const std::string msg = ErrorOf(std::string_view(bytes).substr(0, len));
    EXPECT_THAT(msg, HasSubstr("test.safetensors")) << "length " << len;
  }
  EXPECT_THAT(ErrorOf(bytes.substr(0, 5)), HasSubstr("expected at least 8"));
  EXPECT_THAT(ErrorOf(bytes.substr(0, bytes.size() - 1)), HasSubstr("beyond"));
}

TEST(Safetensors, BadHeaderLength) {
  const std::string h = R"({"x":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})";
  EXPECT_THAT(ErrorOf(Raw(h, "abcd", 1'000'000)), HasSubstr("header length 1000000 exceeds"));
  EXPECT_THAT(ErrorOf(Raw(h, "abcd", ~uint64_t{0})), HasSubstr("exceeds"));  // 2^64 − 1
  EXPECT_THAT(ErrorOf(Raw(h, "abcd", 0)), HasSubstr("malformed JSON"));
  EXPECT_THAT(ErrorOf(Raw(h, "abcd", 10)), HasSubstr("malformed JSON"));
}

TEST(Safetensors, BadJson) {
  EXPECT_THAT(ErrorOf(Raw("{not json", "")), HasSubstr("malformed JSON"));
  EXPECT_THAT(ErrorOf(Raw("[1, 2]", "")), HasSubstr("not an object"));
  EXPECT_THAT(ErrorOf(Raw(std::string("{\"a\xff\":1}"), "")), HasSubstr("malformed JSON"));
  EXPECT_THAT(ErrorOf(Raw(R"({"x": 3})", "")), HasSubstr("'x' is not a JSON object"));
  EXPECT_THAT(ErrorOf(Raw(R"({"__metadata__": {"k": 1}})", "")), HasSubstr("not a string"));
  EXPECT_THAT(ErrorOf(Raw(R"({"__metadata__": [1]})", "")), HasSubstr("__metadata__"));
  const std::string dup = R"({"x":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                          R"("x":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})";
  EXPECT_THAT(ErrorOf(Raw(dup, "abcdefgh")), HasSubstr("repeats the key 'x'"));
}

TEST(Safetensors, BadTensorEntries) {
  auto entry = [](const std::string& info, const std::string& data) {
    return ErrorOf(Raw("{\"t\":" + info + "}", data));
  };
  EXPECT_THAT(entry(R"({"dtype":"F33","shape":[1],"data_offsets":[0,4]})", "abcd"),
              HasSubstr("unknown dtype 'F33'"));
  EXPECT_THAT(entry(R"({"dtype":7,"shape":[1],"data_offsets":[0,4]})", "abcd"),
              HasSubstr("no dtype"));
  EXPECT_THAT(entry(R"({"dtype":"F32","data_offsets":[0,4]})", "abcd"), HasSubstr("no shape"));
  EXPECT_THAT(entry(R"({"dtype":"F32","shape":[-1],"data_offsets":[0,4]})", "abcd"),
              HasSubstr("not a non-negative integer"));
  EXPECT_THAT(entry(R"({"dtype":"F32","shape":[1.5],"data_offsets":[0,4]})", "abcd"),
              HasSubstr("not a non-negative integer"));
  EXPECT_THAT(entry(R"({"dtype":"F32","shape":[1],"data_offsets":[0]})", "abcd"),
              HasSubstr("data_offsets [begin, end]"));
  EXPECT_THAT(entry(R"({"dtype":"F32","shape":[1],"data_offsets":[4,0]})", "abcd"),
              HasSubstr("end before they begin"));
  EXPECT_THAT(entry(R"({"dtype":"F32","shape":[1],"data_offsets":[0,4],"x":1})", "abcd"),
              HasSubstr("unknown field 'x'"));
  // Wrong shape for the bytes: 2 floats need 8 bytes.
  EXPECT_THAT(entry(R"({"dtype":"F32","shape":[2],"data_offsets":[0,4]})", "abcd"),
              AllOf(HasSubstr("shape [2] needs 8 bytes"), HasSubstr("hold 4")));
  // Wrong dtype for the bytes: F64 of shape [1] needs 8.
  EXPECT_THAT(entry(R"({"dtype":"F64","shape":[1],"data_offsets":[0,4]})", "abcd"),
              HasSubstr("needs 8 bytes"));
  EXPECT_THAT(
      entry(R"({"dtype":"F32","shape":[4611686018427387904,4],"data_offsets":[0,4]})", "abcd"),
      HasSubstr("needs too many bytes"));
  EXPECT_THAT(entry(R"({"dtype":"F32","shape":[2],"data_offsets":[0,8]})", "abcd"),
              HasSubstr("beyond the 4 data bytes"));
}

TEST(Safetensors, OverlapsGapsAndTrailingBytes) {
  const std::string a = R"("a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]})";
  EXPECT_THAT(
      ErrorOf(Raw("{" + a + R"(,"b":{"dtype":"F32","shape":[1],"data_offsets":[2,6]}})", "abcdef")),
      HasSubstr("overlaps"));
  EXPECT_THAT(ErrorOf(Raw("{" + a + R"(,"b":{"dtype":"F32","shape":[1],"data_offsets":[8,12]}})",
                          "abcdefghijkl")),
              HasSubstr("4 unused bytes before tensor 'b'"));
  EXPECT_THAT(ErrorOf(Raw("{" + a + "}", "abcdefgh")), HasSubstr("4 bytes after the last tensor"));
  // Two views of the same bytes would alias.
  EXPECT_THAT(
      ErrorOf(Raw("{" + a + R"(,"b":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", "abcd")),
      HasSubstr("overlaps"));
}

TEST(Safetensors, ForeignButValidFilesParse) {
  // Trailing spaces in the header, no metadata, keys in any order, zero-size tensors.
  const std::string h = R"({"b":{"shape":[0],"dtype":"I64","data_offsets":[4,4]},)"
                        R"("a":{"data_offsets":[0,4],"dtype":"U8","shape":[2,2]}}   )";
  const SafetensorsFile f = ParseSafetensors(Raw(h, "wxyz"), "foreign");
  EXPECT_EQ(f.tensors.at("a").data, "wxyz");
  EXPECT_EQ(f.tensors.at("a").dtype, DType::kU8);
  EXPECT_EQ(f.tensors.at("b").NumElements(), 0);
  EXPECT_TRUE(f.metadata.empty());
}

// Random byte corruptions either parse or throw InputError; never anything else.
TEST(Safetensors, RandomCorruptionNeverCrashes) {
  const std::string bytes = SerializeSafetensors(Sample());
  Rng rng(1);
  int errors = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::string b = bytes;
    const int flips = 1 + static_cast<int>(rng.UniformInt(3));
    for (int k = 0; k < flips; ++k) {
      b[rng.UniformInt(static_cast<uint32_t>(b.size()))] = static_cast<char>(rng.UniformInt(256));
    }
    try {
      ParseSafetensors(b, "fuzz");
    } catch (const InputError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 100);
}

}  // namespace
}  // namespace sert
