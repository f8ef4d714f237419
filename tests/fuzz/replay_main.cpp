// Runs a fuzz target's LLVMFuzzerTestOneInput on saved inputs without
// libFuzzer, so any compiler (and the sanitizer build) replays the corpus.
// Usage: fuzz_NAME_replay DIR_OR_FILE...  (directories are walked recursively)
// Exit 1 if an argument does not exist or a directory holds no regular file.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

// Every regular file under `arg` (or `arg` itself), sorted; false with a
// message on stderr if it does not exist, cannot be walked, or is empty.
bool collect_inputs(const std::string& arg, std::vector<fs::path>* out) {
  std::error_code ec;
  const fs::file_status st = fs::status(arg, ec);
  if (ec || !fs::exists(st)) {
    std::fprintf(stderr, "replay: %s: no such file or directory\n", arg.c_str());
    return false;
  }
  if (fs::is_regular_file(st)) {
    out->push_back(arg);
    return true;
  }
  if (!fs::is_directory(st)) {
    std::fprintf(stderr, "replay: %s: neither a regular file nor a directory\n", arg.c_str());
    return false;
  }
  std::vector<fs::path> found;
  fs::recursive_directory_iterator it(arg, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file(ec)) found.push_back(it->path());
  }
  if (ec) {
    std::fprintf(stderr, "replay: %s: %s\n", arg.c_str(), ec.message().c_str());
    return false;
  }
  if (found.empty()) {
    std::fprintf(stderr, "replay: %s: directory holds no input file\n", arg.c_str());
    return false;
  }
  std::sort(found.begin(), found.end());
  out->insert(out->end(), found.begin(), found.end());
  return true;
}

// Feeds one file to the target, in a buffer of exactly its size so that
// AddressSanitizer sees any read past the end.
bool run_input(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "replay: %s: cannot read\n", path.c_str());
    return false;
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  std::unique_ptr<std::uint8_t[]> buf(new std::uint8_t[bytes.size()]);
  std::copy(bytes.begin(), bytes.end(), reinterpret_cast<char*>(buf.get()));
  std::printf("replay: %s (%zu bytes)\n", path.c_str(), bytes.size());
  std::fflush(stdout);  // the last line names the input if the target crashes
  LLVMFuzzerTestOneInput(buf.get(), bytes.size());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR_OR_FILE...\n", argv[0]);
    return 1;
  }
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    if (!collect_inputs(argv[i], &inputs)) return 1;
  }
  for (const fs::path& p : inputs) {
    if (!run_input(p)) return 1;
  }
  std::printf("replay: ran %zu inputs\n", inputs.size());
  return 0;
}
