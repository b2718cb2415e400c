// Plan replay (see plan_replay.h).
#include "sert/planners/plan_replay.h"

#include <charconv>

#include "sert/core/atomic_file.h"
#include "sert/core/error.h"

namespace sert::planners {

namespace {

// Steps beyond this are surely a typo; it also bounds the plan's memory.
constexpr int64_t kMaxSteps = 10'000'000;

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

bool ParseInt(std::string_view s, int64_t& out) {
  if (s.empty()) return false;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

}  // namespace

PlanPolicy PlanPolicy::Parse(std::string_view text, std::string source, int num_uavs) {
  PlanPolicy plan;
  plan.source_ = std::move(source);
  plan.num_uavs_ = num_uavs;
  const std::string& src = plan.source_;
  std::vector<int> line_of;  // line of each entry, for duplicate messages

  size_t start = 0;
  int line_no = 0;
  bool header = false;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = Trim(text.substr(start, end - start));
    start = end + 1;
    ++line_no;
    if (line.empty()) continue;
    if (!header) {
      if (line != "step,uav,action") {
        ThrowInput("{}:{}: expected the header 'step,uav,action', found '{}'", src, line_no, line);
      }
      header = true;
      continue;
    }
    std::string_view fields[3];
    size_t from = 0;
    int n = 0;
    for (; n < 3 && from <= line.size(); ++n) {
      size_t comma = line.find(',', from);
      if (comma == std::string_view::npos) comma = line.size();
      fields[n] = Trim(line.substr(from, comma - from));
      from = comma + 1;
    }
    if (n != 3 || from <= line.size()) {
      ThrowInput("{}:{}: malformed line '{}' (expected step,uav,action)", src, line_no, line);
    }
    int64_t step = 0;
    int64_t uav = 0;
    if (!ParseInt(fields[0], step) || step < 0 || step >= kMaxSteps) {
      ThrowInput("{}:{}: malformed step '{}' (expected an integer in [0, {}))", src, line_no,
                 fields[0], kMaxSteps);
    }
    if (!ParseInt(fields[1], uav)) {
      ThrowInput("{}:{}: malformed uav '{}' (expected an integer)", src, line_no, fields[1]);
    }
    if (uav < 0 || uav >= num_uavs) {
      ThrowInput("{}:{}: uav {} is out of range (the fleet has {} UAVs: 0..{})", src, line_no, uav,
                 num_uavs, num_uavs - 1);
    }
    const auto move = world::ParseMove(fields[2]);
    if (!move) {
      ThrowInput("{}:{}: unknown action '{}' (expected up, down, left or right)", src, line_no,
                 fields[2]);
    }
    const auto slot = static_cast<size_t>(step * num_uavs + uav);
    if (slot >= plan.actions_.size()) {
      plan.actions_.resize(static_cast<size_t>((step + 1) * num_uavs), -1);
      line_of.resize(plan.actions_.size(), 0);
    }
    if (plan.actions_[slot] >= 0) {
      ThrowInput("{}:{}: duplicate entry for step {}, uav {} (first given on line {})", src,
                 line_no, step, uav, line_of[slot]);
    }
    plan.actions_[slot] = static_cast<int8_t>(*move);
    line_of[slot] = line_no;
    ++plan.entries_;
    plan.steps_ = std::max(plan.steps_, static_cast<int>(step) + 1);
  }
  if (!header) ThrowInput("{}: empty plan (expected the header 'step,uav,action')", src);
  return plan;
}

PlanPolicy PlanPolicy::Load(const std::string& path, int num_uavs) {
  return Parse(ReadFile(path), path, num_uavs);
}

world::Move PlanPolicy::Act(const world::Env& env, int uav) {
  const int step = env.step();
  if (uav >= num_uavs_) {
    ThrowInput("plan {}: the environment has UAV {} but the plan was read for {} UAVs", source_,
               uav, num_uavs_);
  }
  const auto slot =
      static_cast<size_t>(step) * static_cast<size_t>(num_uavs_) + static_cast<size_t>(uav);
  if (slot >= actions_.size() || actions_[slot] < 0) {
    ThrowInput("plan {}: no action for UAV {} at step {} (the UAV is alive and must move)", source_,
               uav, step);
  }
  const auto move = static_cast<world::Move>(actions_[slot]);
  if ((env.LegalMask(uav) & (1u << static_cast<int>(move))) == 0) {
    const world::Pos p = env.pos(uav);
    ThrowInput("plan {}: step {}, UAV {} at [{}, {}]: move '{}' is masked ({})", source_, step, uav,
               p.row, p.col, world::MoveName(move),
               env.truth().InBounds(world::Apply(p, move)) ? "known obstacle" : "leaves the grid");
  }
  return move;
}

}  // namespace sert::planners
