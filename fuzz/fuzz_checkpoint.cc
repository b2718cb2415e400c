// libFuzzer target: the checkpoint loader (train/trainer.h Resume). A real checkpoint of a
// two-episode paper-small run (tiny networks, 6-step episodes) is made once; each input then
// replaces one of its files (the first byte picks loop.json, learner.safetensors or replay.bin, the
// rest is the file's content) and the run is resumed for one more episode. Any input must resume or
// throw InputError: never a hang (an all-zero RNG state), a crash or an internal check failure.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#include "sert/core/atomic_file.h"
#include "sert/core/error.h"
#include "sert/train/run_config.h"
#include "sert/train/trainer.h"

namespace fs = std::filesystem;

namespace {

// Removed at exit (libFuzzer ends with exit()).
struct Scratch {
  fs::path dir;
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const fs::path& Base() {
  static const Scratch base{[] {
    const fs::path dir =
        fs::temp_directory_path() / ("sert_fuzz_ckpt_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    sert::train::RunConfig cfg = sert::train::PresetRunConfig("paper-small", "paper");
    cfg.train.episodes = 3;
    cfg.train.checkpoint_every = 1;
    cfg.train.threads = 1;
    cfg.scenario.fleet.endurance_s = 60;  // 6 steps: the loader is under test, not the learning
    cfg.learner.hidden = {8};
    cfg.learner.mixer_hidden = 8;
    cfg.learner.batch_size = 8;
    cfg.learner.learning_starts = 8;
    cfg.replay.capacity = 256;
    sert::train::TrainOptions options;
    options.progress = false;
    options.stop_after = 2;
    sert::train::Train(cfg, "", (dir / "run").string(), options);
    return dir;
  }()};
  return base.dir;
}

// A fresh copy of the base run at `to`. libFuzzer's timer signal (-timeout) can interrupt the
// copy (EINTR, seen once: "cannot copy: Interrupted system call"), which std::filesystem does
// not retry; the harness retries it, so that only the loader under test can fail an input.
void FreshCopy(const fs::path& from, const fs::path& to) {
  for (;;) {
    fs::remove_all(to);
    std::error_code ec;
    fs::copy(from, to, fs::copy_options::recursive, ec);
    if (!ec) return;
    if (ec != std::errc::interrupted) throw fs::filesystem_error("cannot copy", from, to, ec);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* kFiles[] = {"loop.json", "learner.safetensors", "replay.bin"};
  const fs::path run = Base() / "try";
  FreshCopy(Base() / "run", run);
  const std::string_view content(reinterpret_cast<const char*>(data + 1), size - 1);
  sert::WriteFileAtomic(run / "checkpoint" / kFiles[data[0] % 3], content);
  try {
    sert::train::TrainOptions options;
    options.progress = false;
    options.stop_after = 1;
    sert::train::Resume(run.string(), options);
  } catch (const sert::InputError&) {
  } catch (const sert::NumericError&) {
    // A checkpoint whose finite weights diverge on the next step: reported as exit code 3.
  }
  return 0;
}
