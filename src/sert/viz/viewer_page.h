// The episode viewer (issue 17): one self-contained HTML page drawing one episode's viewer
// JSON (trace_episode.h). The page's markup, style and script are viewer.html, compiled in
// at build time (src/sert/CMakeLists.txt); the data goes in as embedded JSON, so the file
// needs no network and no server.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace sert::viz {

// viewer.html as built in (generated viewer_template.cc).
std::string_view ViewerTemplate();

// The page for `episode`: the template with the JSON in place of its data marker. Every
// `<` of the JSON is written \u003c, so no value can close the script element.
std::string ViewerPage(const nlohmann::json& episode);

}  // namespace sert::viz
