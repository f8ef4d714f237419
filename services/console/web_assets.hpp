// The web console's page (services/console/web/), compiled into the program
// by CMake (embed_web_assets.cmake writes web_assets.cpp): no file to
// install, nothing fetched at run time.
#pragma once

#include <string_view>
#include <vector>

namespace afeis::services {

struct WebAsset {
  std::string_view path;  // "/index.html", "/app.js", "/style.css"
  std::string_view type;  // its Content-Type
  std::string_view body;
};

const std::vector<WebAsset>& web_assets();

}  // namespace afeis::services
