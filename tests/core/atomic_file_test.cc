// Atomic file writes (temporary file + rename) and whole-file reads.
#include "sert/core/atomic_file.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/temp_dir.h"
#include "sert/core/error.h"

namespace sert {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = testutil::ProcessTempDir() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(AtomicFile, WritesAndLeavesNoTemporaryFile) {
  const fs::path dir = FreshDir("write");
  const fs::path file = dir / "out.csv";
  WriteFileAtomic(file, "a,b\n1,2\n");
  EXPECT_EQ(ReadFile(file), "a,b\n1,2\n");
  EXPECT_EQ(Listing(dir), std::vector<std::string>({"out.csv"}));
  WriteFileAtomic(file, "replaced");  // overwrite in place
  EXPECT_EQ(ReadFile(file), "replaced");
  EXPECT_EQ(Listing(dir), std::vector<std::string>({"out.csv"}));
  WriteFileAtomic(file, "");
  EXPECT_EQ(ReadFile(file), "");
  EXPECT_EQ(fs::file_size(file), 0u);
}

TEST(AtomicFile, BinaryAndLargeContentRoundTrips) {
  const fs::path dir = FreshDir("binary");
  std::string content;
  for (int k = 0; k < (3 << 20); ++k) content += static_cast<char>((k * 131) & 0xff);
  WriteFileAtomic(dir / "blob.bin", content);
  EXPECT_EQ(ReadFile(dir / "blob.bin"), content);
  EXPECT_EQ(Listing(dir), std::vector<std::string>({"blob.bin"}));
}

TEST(AtomicFile, CreatesMissingFolders) {
  const fs::path dir = FreshDir("nested");
  const fs::path file = dir / "a" / "b" / "c.txt";
  WriteFileAtomic(file, "x");
  EXPECT_EQ(ReadFile(file), "x");
  EXPECT_EQ(Listing(dir / "a" / "b"), std::vector<std::string>({"c.txt"}));
}

TEST(AtomicFile, ErrorsNameThePath) {
  const fs::path dir = FreshDir("errors");
  { std::ofstream(dir / "plain") << "I am a file"; }
  try {
    WriteFileAtomic(dir / "plain" / "child.txt", "x");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "plain").string()), std::string::npos) << e.what();
  }
  // Writing over a folder fails at the rename and cleans up its temporary file.
  fs::create_directories(dir / "folder" / "inside");
  EXPECT_THROW(WriteFileAtomic(dir / "folder", "x"), InputError);
  EXPECT_EQ(Listing(dir), std::vector<std::string>({"folder", "plain"}));
  try {
    ReadFile(dir / "missing.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read '" + (dir / "missing.txt").string() + "'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace sert
