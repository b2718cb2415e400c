// Save and load of the learner family (DESIGN.md §4 "parameters are saved in the safetensors
// format"): the metadata that says which learner a file belongs to (format version, algo,
// fleet, grid, shared network), RNG states and Adam moments as tensors and metadata, and the
// checked reads that turn a damaged or foreign file into one InputError naming it.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "sert/core/rng.h"
#include "sert/core/safetensors.h"
#include "sert/nn/adam.h"

namespace sert::agents {

// The identity of a learner's files.
struct LearnerShape {
  std::string algo;
  int uavs = 0;
  int rows = 0;
  int cols = 0;
  bool shared = false;
  bool uav_id = true;    // a shared network's input holds the UAV's index one-hot
  int state_blocks = 0;  // the mixers' state: 0 the grid's planes, G a summary of G × G blocks
  bool mixer_per_uav = false;  // the SERT mixer's weights come per UAV slot (any fleet)
  bool idle_input = false;     // the window observation holds the idle input
  double move_prior = 0;       // learner.move_prior of the networks' outputs
};

void AddShapeMetadata(const LearnerShape& shape, SafetensorsFile& file);
// InputError naming `path` and the first key that differs.
void CheckShapeMetadata(const LearnerShape& shape, const SafetensorsFile& file,
                        const std::string& path);
// Whether a model file of another grid or fleet can fly on `shape`'s: the format, the algorithm,
// shared against per-UAV networks and the mixers' state must agree (else InputError naming
// `path` and the key). A grid may differ only where the observation's size does not depend on
// it (`size_free_grid`: the window frame), a fleet size only with one network shared by the
// UAVs (its UAV one-hot spans every slot). Returns whether the mixer loads as well
// (MixerFits).
bool CheckModelFits(const LearnerShape& shape, const SafetensorsFile& file, const std::string& path,
                    bool size_free_grid);

// Whether the mixer of a model file with this metadata fits a learner of `rows` x `cols` cells
// and `uavs` UAVs: its output is one weight per UAV, so the fleet must be the file's unless the
// weights come per UAV slot (mixer_per_uav), and its input is the whole grid unless the file's
// mixers read the summary state.
bool MixerFits(const SafetensorsFile& file, int rows, int cols, int uavs);
// The file's mixer state as LearnerShape::state_blocks: 0 without the key (the grid's planes);
// InputError naming `path` for a value that is not a summary of 1–32 blocks.
int MixerStateBlocks(const SafetensorsFile& file, const std::string& path);
// Whether the file's SERT mixer gives its weights per UAV slot (metadata mixer_per_uav = 1);
// InputError naming `path` for another value or without the summary state.
bool MixerPerUav(const SafetensorsFile& file, const std::string& path);

// A metadata value; InputError naming the key when it is missing.
std::string Meta(const SafetensorsFile& file, const std::string& key, const std::string& path);
// A metadata integer in [lo, hi]; InputError naming key and value otherwise.
int64_t MetaInt(const SafetensorsFile& file, const std::string& key, const std::string& path,
                int64_t lo, int64_t hi);

std::string RngString(const Rng& rng);
// The 64 hex digits of RngString; InputError for anything else, and for the all-zero state
// (xoshiro would return 0 for ever).
std::array<uint64_t, 4> ParseRng(const std::string& text, const std::string& path);

void AppendAdam(const nn::Adam& adam, const std::string& prefix, SafetensorsFile& file);
void LoadAdam(const SafetensorsFile& file, const std::string& prefix, const std::string& path,
              nn::Adam& adam);

}  // namespace sert::agents
