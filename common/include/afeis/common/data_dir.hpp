// Where the program finds its shipped files (models, keymaps, gesture
// scripts, QoS profiles, launch sets, the security script) at run time: in
// the source tree it was built from, or in an installed prefix (the Debian
// package: /usr/share/afeis), laid out as the source tree (docs/deploy.md).
#pragma once

#include <string>

namespace afeis {

// The data directory: $AFEIS_DATA_DIR when set and not empty; else, when
// this program runs from an installed prefix (its executable is
// PREFIX/bin/NAME and PREFIX/share/afeis is a directory), PREFIX/share/afeis;
// else the source tree of the build. Never fails: a directory that does not
// hold a file shows when that file is opened, where its path is named.
std::string data_dir();

// data_dir() + "/" + `relative` (e.g. "models/gestures.afm").
std::string data_path(const std::string& relative);

// data_dir()'s choice, with its inputs given: `env` ($AFEIS_DATA_DIR, null
// when unset), `executable` (the resolved /proc/self/exe, empty when
// unknown) and `source_dir` (the build's source tree). For tests.
std::string choose_data_dir(const char* env, const std::string& executable, const std::string& source_dir);

}  // namespace afeis
