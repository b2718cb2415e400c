// The viewer page from its template and an episode (see viewer_page.h).
#include "sert/viz/viewer_page.h"

#include <stdexcept>

namespace sert::viz {

namespace {
constexpr std::string_view kDataMarker = "\"__SERT_EPISODE_JSON__\"";
}  // namespace

std::string ViewerPage(const nlohmann::json& episode) {
  const std::string_view page = ViewerTemplate();
  const size_t at = page.find(kDataMarker);
  if (at == std::string_view::npos) throw std::logic_error("viewer.html has no data marker");
  const std::string data = episode.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(page.size() + data.size() + data.size() / 8);
  out.append(page.substr(0, at));
  for (char ch : data) {
    if (ch == '<') {
      out += "\\u003c";
    } else {
      out += ch;
    }
  }
  out.append(page.substr(at + kDataMarker.size()));
  return out;
}

}  // namespace sert::viz
