// The checks every file argument of the afeis programs goes through: an input
// read whole, an output folder or file proved writable before the long work
// starts. Every error names the path and says why; no call throws.
#pragma once

#include <cstddef>
#include <string>

#include "afeis/common/result.hpp"

namespace afeis {

// The largest file read_file reads (a model, a configuration) [B].
inline constexpr std::size_t kMaxFileBytes = std::size_t{1} << 30;

// The whole content of the file at `path`. Error, naming the path: "PATH: is
// a directory, not a file", "PATH: cannot open: No such file or directory",
// "PATH: cannot open: not a regular file (a FIFO)" (never opened, so never
// blocks); nothing is returned then.
Result<std::string> read_file(const std::string& path);

// Ok when `path` names an existing file (not a directory) that can be opened
// for reading; the errors are read_file's. Reads nothing.
Status check_input_file(const std::string& path);

// Whether an output file's missing folders are made by its writer.
enum class Folders { kMustExist, kCreated };

// Ok when a file can be written at `path` now: it is not a directory, an
// existing file there can be opened for writing (it is not changed), and a
// new file can be created in its folder (proved by creating and removing an
// empty probe file; an output is replaced through a file beside it). With
// Folders::kCreated a missing folder is fine when its nearest existing parent
// lets folders be created. Error, naming the path: "PATH: is a directory",
// "PATH: the folder DIR does not exist", "PATH: cannot create files in
// DIR: Permission denied". Call it before the work that produces the file.
Status check_output_file(const std::string& path, Folders folders = Folders::kMustExist);

// Ok when `dir` is a directory files can be created in, or can be made one
// (its nearest existing parent is a directory that lets folders be created).
// Creates nothing that stays. Error, naming the path: "DIR: is not a
// directory", "DIR: cannot create it in PARENT: Read-only file system".
Status check_output_dir(const std::string& dir);

}  // namespace afeis
