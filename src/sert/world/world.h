// The immutable world of a scenario (DESIGN.md §2): grid size, cell side and step duration,
// endurance in steps, the base map (loaded or open, before random obstacles; with
// map.generator the open grid each episode's generated layout replaces), fixed starts and the
// UGV's cell. Built once from a validated ScenarioConfig and shared by every episode;
// the mutable part of an episode lives in Env.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sert/world/grid_map.h"
#include "sert/world/map_generators.h"
#include "sert/world/scenario.h"

namespace sert::world {

// Steps one episode may take (endurance_s / dt): a bound on what a trace, a plan or a learning
// curve holds per episode, far above the paper's 180.
inline constexpr int kMaxEpisodeSteps = 1'000'000;

class World {
 public:
  // Validates `cfg` against the map and builds the world. Relative map paths resolve against
  // `base_dir` first, then the working folder. Throws InputError naming key or file.
  static std::shared_ptr<const World> Make(const ScenarioConfig& cfg,
                                           const std::string& base_dir = "");

  const ScenarioConfig& config() const { return cfg_; }
  int rows() const { return map_.rows(); }
  int cols() const { return map_.cols(); }
  int cells() const { return map_.size(); }
  int num_uavs() const { return num_uavs_; }
  double cell_m() const { return cell_m_; }
  double cell_area_m2() const { return cell_m_ * cell_m_; }
  double dt_s() const { return dt_s_; }  // one move of cell_m at speed_mps
  int max_steps() const { return max_steps_; }
  const GridMap& base_map() const { return map_; }
  // map.generator, parsed; the map a crop is cut from (MapGenerator::kCrops only, else null).
  MapGenerator generator() const { return generator_; }
  const GridMap* crop_source() const { return crop_source_ ? &*crop_source_ : nullptr; }
  const std::vector<Pos>& fixed_starts() const { return starts_; }  // empty: random
  Pos UgvCellAt(int step) const;
  const RewardConfig& rewards() const { return cfg_.rewards; }

 private:
  World() = default;
  ScenarioConfig cfg_;
  GridMap map_;
  MapGenerator generator_ = MapGenerator::kNone;
  std::optional<GridMap> crop_source_;
  std::vector<Pos> starts_;
  int num_uavs_ = 0;
  double cell_m_ = 0;
  double dt_s_ = 0;
  int max_steps_ = 0;
  std::vector<Pos> ugv_path_;
};

}  // namespace sert::world
