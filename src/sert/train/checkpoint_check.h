// Validation of what a resume or an evaluation reads back (DESIGN.md §1 train: checkpoints):
// a checkpoint's loop state (checkpoint/loop.json), the learner state beside it
// (checkpoint/learner.safetensors) and a trained model (model.safetensors). Everything is
// checked when it is read, before any of it is used, so a corrupt or edited file is an
// InputError naming the file, the key and the value (exit code 2), never a hang (an all-zero
// RNG state), a silent acceptance (an episode past the end, a curve cut short, a NaN weight
// resumed as "the last good checkpoint") or an internal check failure.
//
// Integrity: loop.json carries the CRC-32 of the two files beside it and one of its own
// content ("files", "checksum"); the safetensors files carry theirs (core/safetensors.h).
// Files written before checksums existed (SERT 0.1) are accepted with a warning on stderr:
// everything else about them is still validated (layout, ranges, finiteness), and refusing
// them would strand trainings of hours for a check that those files never had.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "sert/core/safetensors.h"

namespace sert::train {

// The training loop's own part of a checkpoint.
struct CheckpointLoop {
  int episode = 0;          // episodes finished
  long long env_steps = 0;  // environment steps taken
  std::array<uint64_t, 4> act_rng{};
  double wall_s = 0;
  double setup_wall_s = 0;          // part of wall_s; optional in loop.json (0 when absent)
  std::vector<int> recent_success;  // the last min(episode, 100) episodes, 0 or 1
  std::string curve;                // learning_curve.csv up to `episode`
};

// What a loop state is checked against: the run's config and world.
struct CheckpointLimits {
  int episodes = 0;           // train.episodes
  int max_episode_steps = 0;  // world's steps per episode
  std::string curve_header;   // learning_curve.csv's first line, with its '\n'
};

// loop.json's text for `loop`, with the CRC-32 of the files beside it (name -> bytes).
std::string FormatLoopJson(const CheckpointLoop& loop,
                           const std::vector<std::pair<std::string, std::string_view>>& files);

// Parses and validates loop.json (`source` names it). `dir` is the checkpoint folder: the
// files named in "files" are verified there. Returns the state; InputError when anything is
// malformed, out of range, inconsistent or fails its checksum.
CheckpointLoop ParseLoopJson(std::string_view text, const std::string& source,
                             const std::filesystem::path& dir, const CheckpointLimits& limits);

// The learner-state metadata and tensors, as the learner will read them: every counter an
// integer in range ("train_steps", "*step"), every RNG state ("*rng") 64 hex digits and not
// all zero, every F32 tensor finite. `train_steps` is the learning curve's last value (-1: not
// known). Returns the learner's train_steps.
long long CheckLearnerState(const SafetensorsFile& file, const std::string& source,
                            long long curve_train_steps);

// A trained model: every F32 tensor finite (an all-NaN network would be evaluated as a policy
// that never succeeds), and a warning when it carries no checksums.
void CheckModel(const SafetensorsFile& file, const std::string& source);

// The learning curve's last train_steps value (-1 when it has no data line).
long long LastCurveTrainSteps(std::string_view curve);

// Prints "sert: warning: FILE carries no checksums ..." once per file.
void WarnNoChecksums(const std::string& source);

}  // namespace sert::train
