// Builds the immutable World from a ScenarioConfig: cell size (fixed or from the camera,
// paper §3.1.1), grid size, dt and endurance in steps, the base map and the map-dependent
// validation (starts, UGV cell, fault UAV indices).
#include "sert/world/world.h"

#include <cmath>
#include <filesystem>

#include "sert/core/error.h"
#include "sert/world/start_layout.h"

namespace sert::world {

namespace {

std::string ResolveMapPath(const std::string& file, const std::string& base_dir) {
  namespace fs = std::filesystem;
  const fs::path p(file);
  if (p.is_absolute() || base_dir.empty()) return file;
  const fs::path candidate = fs::path(base_dir) / p;
  if (fs::exists(candidate)) return candidate.string();
  return file;
}

Pos CheckCell(const GridMap& map, int row, int col, const std::string& key) {
  if (row < 0 || col < 0 || row >= map.rows() || col >= map.cols()) {
    ThrowInput("config error: {} = [{}, {}] lies outside the {}x{} grid", key, row, col, map.rows(),
               map.cols());
  }
  return {static_cast<int16_t>(row), static_cast<int16_t>(col)};
}

// Fixed starts on a fixed map are one layout for every episode: a trapped one
// (start_layout.h) could never be finished, so it is refused here.
void CheckFixedStarts(const World& w) {
  const auto& cfg = w.config();
  std::vector<uint8_t> flies(static_cast<size_t>(w.num_uavs()), 1);
  for (const auto& f : cfg.faults.failure) {
    if (f.at_step == 0 || f.after_cells == 0) flies[static_cast<size_t>(f.uav)] = 0;
  }
  StartLayoutScratch scratch;
  if (!StartsTrapped(w.base_map(), w.fixed_starts(), flies, scratch)) return;
  std::string cells;
  for (const Pos p : w.fixed_starts())
    cells += fmt::format("{}[{}, {}]", cells.empty() ? "" : ", ", p.row, p.col);
  ThrowInput(
      "config error: the fleet starts {}{} admit no first move without a collision (UAVs in "
      "dead ends that share one exit, or boxed in by each other; DESIGN.md §2, Starts): no "
      "episode could be finished; choose other start cells",
      cells, cfg.map.file.empty() ? "" : fmt::format(" on map '{}'", cfg.map.file));
}

}  // namespace

std::shared_ptr<const World> World::Make(const ScenarioConfig& cfg, const std::string& base_dir) {
  ValidateScenario(cfg);
  auto w = std::shared_ptr<World>(new World());
  w->cfg_ = cfg;
  const auto& area = cfg.area;
  w->cell_m_ = area.cell_m;
  if (area.cell_from_camera) {
    constexpr double kPi = 3.14159265358979323846;
    const double r_fov = area.altitude_m * std::tan(area.camera_half_angle_deg * kPi / 180.0);
    w->cell_m_ = std::sqrt(2.0) * r_fov;  // inscribed square of the footprint
  }
  w->generator_ = ParseMapGenerator(cfg.map.generator);
  const bool generated = w->generator_ != MapGenerator::kNone;
  if (generated && w->generator_ != MapGenerator::kCrops && !cfg.map.file.empty()) {
    ThrowInput(
        "config error: map.generator = \"{}\" draws the whole grid each episode; map.file "
        "must be empty (\"crops\" cuts windows of map.file)",
        cfg.map.generator);
  }
  if (generated && !cfg.fleet.starts.empty()) {
    ThrowInput(
        "config error: map.generator = \"{}\" draws a fresh layout each episode, so the "
        "starts are drawn on its free cells: fleet.starts must be empty",
        cfg.map.generator);
  }
  if (w->generator_ == MapGenerator::kCrops && cfg.map.file.empty()) {
    ThrowInput("config error: map.generator = \"crops\" cuts windows of map.file, which is empty");
  }
  if (!cfg.map.file.empty() && !generated) {
    w->map_ = LoadMap(ResolveMapPath(cfg.map.file, base_dir));
  } else {
    const double rows = std::ceil(area.height_m / w->cell_m_ - 1e-9);
    const double cols = std::ceil(area.width_m / w->cell_m_ - 1e-9);
    if (rows * cols > 4096.0 * 4096.0 || rows > 4096 || cols > 4096) {
      ThrowInput("config error: area of {} x {} m with {} m cells gives {} x {} cells (max 4096)",
                 area.width_m, area.height_m, w->cell_m_, rows, cols);
    }
    w->map_ = GridMap(static_cast<int>(rows), static_cast<int>(cols));
  }
  if (w->generator_ == MapGenerator::kCrops) {
    w->crop_source_ = LoadMap(ResolveMapPath(cfg.map.file, base_dir));
    if (w->crop_source_->rows() < w->map_.rows() || w->crop_source_->cols() < w->map_.cols()) {
      ThrowInput(
          "config error: map.generator = \"crops\" cuts {} x {} windows of map '{}', which has "
          "{} x {} cells",
          w->map_.rows(), w->map_.cols(), cfg.map.file, w->crop_source_->rows(),
          w->crop_source_->cols());
    }
  }
  const GridMap& map = w->map_;
  w->num_uavs_ = cfg.fleet.uavs;
  if (!map.starts().empty()) {
    // Start cells in the map fix the fleet size and the starts (DESIGN.md §2).
    w->starts_ = map.starts();
    w->num_uavs_ = static_cast<int>(w->starts_.size());
    if (w->num_uavs_ > kMaxUavs)
      ThrowInput("map '{}' marks {} start cells; at most {} UAVs are supported", cfg.map.file,
                 w->num_uavs_, kMaxUavs);
  } else if (!cfg.fleet.starts.empty()) {
    if (static_cast<int>(cfg.fleet.starts.size()) != cfg.fleet.uavs) {
      ThrowInput("config error: fleet.starts has {} cells but fleet.uavs = {}",
                 cfg.fleet.starts.size(), cfg.fleet.uavs);
    }
    for (size_t i = 0; i < cfg.fleet.starts.size(); ++i) {
      const auto [r, c] = cfg.fleet.starts[i];
      const Pos p = CheckCell(map, r, c, fmt::format("fleet.starts[{}]", i));
      if (map.Blocked(p))
        ThrowInput("config error: fleet.starts[{}] = [{}, {}] is an obstacle", i, r, c);
      for (size_t j = 0; j < i; ++j) {
        if (w->starts_[j] == p)
          ThrowInput("config error: fleet.starts[{}] repeats fleet.starts[{}]", i, j);
      }
      w->starts_.push_back(p);
    }
  }
  const int free_cells = map.CountFree();
  if (free_cells < w->num_uavs_) {
    ThrowInput("config error: {} UAVs need {} free cells, the map has {}", w->num_uavs_,
               w->num_uavs_, free_cells);
  }
  if (cfg.map.obstacles > free_cells - w->num_uavs_) {
    ThrowInput("config error: map.obstacles = {} does not fit: {} free cells and {} UAVs",
               cfg.map.obstacles, free_cells, w->num_uavs_);
  }
  w->dt_s_ = w->cell_m_ / cfg.fleet.speed_mps;
  // In double first: a huge endurance over a tiny cell would overflow the cast to int.
  const double steps = std::floor(cfg.fleet.endurance_s / w->dt_s_ + 1e-9);
  if (!(steps <= kMaxEpisodeSteps)) {
    ThrowInput(
        "config error: fleet.endurance_s = {} at {} s per step gives {} steps per episode, more "
        "than the {} an episode may take",
        cfg.fleet.endurance_s, w->dt_s_, steps, kMaxEpisodeSteps);
  }
  w->max_steps_ = static_cast<int>(steps);
  if (w->max_steps_ < 1) {
    ThrowInput("config error: fleet.endurance_s = {} is shorter than one step ({} s)",
               cfg.fleet.endurance_s, w->dt_s_);
  }
  if (!cfg.comms.ugv_cell.empty()) {
    w->ugv_path_.push_back(
        CheckCell(map, cfg.comms.ugv_cell[0], cfg.comms.ugv_cell[1], "comms.ugv_cell"));
  } else if (cfg.comms.ugv_path.empty()) {
    w->ugv_path_.push_back(
        {static_cast<int16_t>(map.rows() / 2), static_cast<int16_t>(map.cols() / 2)});
  }
  for (size_t i = 0; i < cfg.comms.ugv_path.size(); ++i) {
    const auto [r, c] = cfg.comms.ugv_path[i];
    w->ugv_path_.push_back(CheckCell(map, r, c, fmt::format("comms.ugv_path[{}]", i)));
  }
  for (size_t k = 0; k < cfg.faults.comm_loss.size(); ++k) {
    if (cfg.faults.comm_loss[k].uav >= w->num_uavs_) {
      ThrowInput("config error: faults.comm_loss[{}].uav = {} but the fleet has {} UAVs", k,
                 cfg.faults.comm_loss[k].uav, w->num_uavs_);
    }
  }
  for (size_t k = 0; k < cfg.faults.failure.size(); ++k) {
    if (cfg.faults.failure[k].uav >= w->num_uavs_) {
      ThrowInput("config error: faults.failure[{}].uav = {} but the fleet has {} UAVs", k,
                 cfg.faults.failure[k].uav, w->num_uavs_);
    }
  }
  if (!w->starts_.empty() && cfg.map.obstacles == 0) CheckFixedStarts(*w);
  return w;
}

Pos World::UgvCellAt(int step) const {
  const size_t k = std::min(static_cast<size_t>(std::max(step, 0)), ugv_path_.size() - 1);
  return ugv_path_[k];
}

}  // namespace sert::world
