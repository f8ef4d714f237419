// A FileSystem for tests that fails chosen calls the way a disk does: a write
// that fails, one that writes part of its bytes and then fails, a full disk, a
// sync or a truncate that fails. Every call it lets through goes to a real
// FileSystem underneath (the POSIX one unless told), so the files are real and
// a test reopens them through the real one to see what is on disk.
#pragma once

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "afeis/common/file_system.hpp"
#include "afeis/common/result.hpp"

namespace afeis::testing {

// Faults are armed by the test and count calls from the moment they are
// armed: `nth` 1 is the next call. Each fires once, except the full disk,
// which stays full until heal(). Not thread-safe, as a journal is not.
class FaultyFileSystem : public FileSystem {
 public:
  explicit FaultyFileSystem(FileSystem& real = FileSystem::posix()) : real_(real) {}

  // The `nth` write from now fails with `error`, writing nothing.
  void fail_write(int nth = 1, int error = EIO) { write_ = Shot{nth, error, 0}; }
  // The `nth` write from now writes only its first `bytes` bytes, then fails
  // with `error`: what a kill or an I/O error mid-write leaves.
  void write_partly(std::size_t bytes, int nth = 1, int error = EIO) { write_ = Shot{nth, error, bytes}; }
  // The disk is full once `bytes` more bytes are written: a write that does
  // not fit writes what fits, then fails with ENOSPC, as does every write
  // after it until heal().
  void fill_disk_after(std::size_t bytes) {
    disk_full_ = true;
    space_left_ = bytes;
  }
  // The `nth` fdatasync from now fails with `error`, having synced nothing.
  void fail_sync(int nth = 1, int error = EIO) { sync_ = Shot{nth, error, 0}; }
  // The `nth` ftruncate from now fails with `error`, leaving the file as it is.
  void fail_truncate(int nth = 1, int error = EIO) { truncate_ = Shot{nth, error, 0}; }
  // Disarms every fault: from now on every call goes through.
  void heal() {
    write_ = sync_ = truncate_ = Shot{};
    disk_full_ = false;
  }

  // Calls seen, whether they failed or not.
  int writes() const { return writes_; }
  int syncs() const { return syncs_; }
  int truncates() const { return truncates_; }
  // The directories given to sync_directory, in order.
  const std::vector<std::string>& synced_directories() const { return synced_directories_; }

  Status create_directories(const std::string& dir) override { return real_.create_directories(dir); }
  Result<Opened> open_append(const std::string& path) override { return real_.open_append(path); }
  Result<std::string> read_all(File file) override { return real_.read_all(file); }

  Status write(File file, std::string_view data) override {
    ++writes_;
    if (write_.fires()) {
      const std::string_view part = data.substr(0, write_.keep);
      if (!part.empty()) AFEIS_CHECK(real_.write(file, part));
      return reason(write_.error);
    }
    if (disk_full_ && data.size() > space_left_) {
      const std::string_view part = data.substr(0, space_left_);
      space_left_ = 0;
      if (!part.empty()) AFEIS_CHECK(real_.write(file, part));
      return reason(ENOSPC);
    }
    AFEIS_CHECK(real_.write(file, data));
    if (disk_full_) space_left_ -= data.size();
    return Status::Ok();
  }

  Status sync_data(File file) override {
    ++syncs_;
    if (sync_.fires()) return reason(sync_.error);
    return real_.sync_data(file);
  }

  Status truncate(File file, std::uint64_t size) override {
    ++truncates_;
    if (truncate_.fires()) return reason(truncate_.error);
    return real_.truncate(file, size);
  }

  Status sync_directory(const std::string& dir) override {
    synced_directories_.push_back(dir);
    return real_.sync_directory(dir);
  }

  Status close(File file) override { return real_.close(file); }

 private:
  // A fault that fires on the countdown-th call, once.
  struct Shot {
    int countdown = 0;  // 0: disarmed
    int error = 0;
    std::size_t keep = 0;  // bytes a failing write still writes
    bool fires() { return countdown > 0 && --countdown == 0; }
  };
  // The error a POSIX call failing with `error` gives.
  static Error reason(int error) { return Error{std::strerror(error)}; }

  FileSystem& real_;
  Shot write_, sync_, truncate_;
  bool disk_full_ = false;
  std::size_t space_left_ = 0;  // [B], while the disk is full
  int writes_ = 0, syncs_ = 0, truncates_ = 0;
  std::vector<std::string> synced_directories_;
};

}  // namespace afeis::testing
