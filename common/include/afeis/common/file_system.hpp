// The file operations under the journals, behind an interface on the model
// of leveldb's Env, so that a test can make a write, a sync or a truncate
// fail the way a disk does and check what the journal promised.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "afeis/common/result.hpp"

namespace afeis {

// Every error is the operating system's reason alone ("No space left on
// device"): the caller knows which file it was and what it was doing, and
// names both. No call throws. A FileSystem is used from one thread at a time.
class FileSystem {
 public:
  // A file opened by this FileSystem (for the POSIX one, its descriptor).
  // Only the FileSystem that opened it may use it.
  using File = int;

  virtual ~FileSystem() = default;

  // The real file system, through POSIX calls: the default of every journal.
  // It lives until the program exits.
  static FileSystem& posix();

  // Creates `dir` and every missing parent; Ok when it exists already.
  // Error: a part of the path is not a directory, or may not be created.
  virtual Status create_directories(const std::string& dir) = 0;

  struct Opened {
    File file;
    bool created;  // the file did not exist before this open
  };
  // Opens `path` to read it from the start and to append to it, creating it
  // (mode 0644) when missing. Error: it cannot be opened or created (a
  // directory, no permission); then nothing is open.
  virtual Result<Opened> open_append(const std::string& path) = 0;

  // Reads from the file's offset to its end. Error: a read failed; what was
  // read before is lost.
  virtual Result<std::string> read_all(File file) = 0;

  // Writes all of `data` at the end of the file. Error: a write failed (the
  // disk is full, an I/O error); the start of `data` may have been written.
  virtual Status write(File file, std::string_view data) = 0;

  // Makes the file's data and its size durable (fdatasync). Error: they may
  // not be on disk; what was written since the last sync is not to be trusted.
  virtual Status sync_data(File file) = 0;

  // Cuts the file to its first `size` bytes [B]. Error: it still holds what it
  // held.
  virtual Status truncate(File file, std::uint64_t size) = 0;

  // Makes the entries of directory `dir` durable, so that a file just created
  // in it survives a crash. Error: the new entry may not be on disk.
  virtual Status sync_directory(const std::string& dir) = 0;

  // Closes the file; it is closed even when this fails (the error says that
  // data written since the last sync may be lost).
  virtual Status close(File file) = 0;
};

}  // namespace afeis
