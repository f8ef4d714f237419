// The data directory: $AFEIS_DATA_DIR, an installed prefix's share/afeis, or
// the source tree.
#include "afeis/common/data_dir.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace afeis {

namespace fs = std::filesystem;

std::string choose_data_dir(const char* env, const std::string& executable, const std::string& source_dir) {
  if (env != nullptr && *env != '\0') return env;
  if (!executable.empty()) {
    const fs::path bin = fs::path(executable).parent_path();
    if (bin.filename() == "bin") {
      const fs::path share = bin.parent_path() / "share" / "afeis";
      std::error_code ec;
      if (fs::is_directory(share, ec)) return share.string();
    }
  }
  return source_dir;
}

std::string data_dir() {
  // Resolved each call: cheap, and a test may set $AFEIS_DATA_DIR.
  std::string exe(4096, '\0');
  const ssize_t n = ::readlink("/proc/self/exe", exe.data(), exe.size());
  exe.resize(n > 0 && static_cast<std::size_t>(n) < exe.size() ? static_cast<std::size_t>(n) : 0);
  return choose_data_dir(std::getenv("AFEIS_DATA_DIR"), exe, AFEIS_SOURCE_DIR);
}

std::string data_path(const std::string& relative) { return data_dir() + "/" + relative; }

}  // namespace afeis
