// One episode of a `--trace` CSV (planners/trace.h) as the JSON the episode viewer draws
// (viewer_page.h; issue 17): the grid and its true obstacles, the UGV's cell, the starts,
// then for every step the covered count, the obstacles new to the UGV's map and each acting
// UAV's cell, move, reward, link, prediction layer changes, failure and return, plus a
// summary computed from the rows (steps, time, coverage, overlap, return, faults).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace sert::viz {

// Episodes present in a trace, in file order.
struct TraceEpisodes {
  int first = -1;  // -1: none
  int last = -1;
  int count = 0;
};

// Parses `csv` (named `source` in errors) and returns episode `episode`:
//   {"label", "episode", "rows", "cols", "dt_s", "cell_m", "to_cover", "ugv": [r, c],
//    "starts": [[r, c]...], "obstacles": [[r, c]...],
//    "steps": [{"covered": n, "known": [[r, c]...],
//               "uavs": [{"uav", "r", "c", "a", "b", "rw", "cn", "al", "rt", "ov", "hd",
//                         "pr": [r, c] | null, "pd": [[r, c]...], "rv": [[r, c]...]}...]}...],
//    "summary": {...}}
// steps[k] is step k of the trace (the state after k + 1 steps). Throws InputError naming
// the file, line and column for a malformed trace, a trace without the viewer's columns
// (written before they existed) and an episode the trace does not hold.
nlohmann::json ReadTraceEpisode(std::string_view csv, const std::string& source, int episode);

// The episodes a trace holds (only the episode column is read).
TraceEpisodes ListTraceEpisodes(std::string_view csv);

}  // namespace sert::viz
