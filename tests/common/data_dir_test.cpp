// The data directory's order: $AFEIS_DATA_DIR, an installed prefix's
// share/afeis beside the executable's bin/, the source tree. The installed
// case end to end: tests/package (the .deb in a clean Debian root).
#include "afeis/common/data_dir.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "temp_dir.hpp"

namespace afeis {
namespace {

using afeis::testing::TempDir;

TEST(DataDirTest, TheEnvironmentWinsOverAnInstalledPrefix) {
  TempDir prefix("data-dir");
  std::filesystem::create_directories(prefix.file("share/afeis"));
  EXPECT_EQ(choose_data_dir("/srv/afeis", prefix.file("bin/afeis"), "/src"), "/srv/afeis");
}

TEST(DataDirTest, AnInstalledProgramUsesItsPrefixsShareAfeis) {
  TempDir prefix("data-dir");
  std::filesystem::create_directories(prefix.file("share/afeis"));
  EXPECT_EQ(choose_data_dir(nullptr, prefix.file("bin/afeis"), "/src"), prefix.file("share/afeis"));
  EXPECT_EQ(choose_data_dir("", prefix.file("bin/afeis"), "/src"), prefix.file("share/afeis"));
}

TEST(DataDirTest, TheSourceTreeWhenThePrefixHasNoShareAfeisOrTheProgramIsNotInBin) {
  TempDir prefix("data-dir");
  EXPECT_EQ(choose_data_dir(nullptr, prefix.file("bin/afeis"), "/src"), "/src");  // no share/afeis
  std::filesystem::create_directories(prefix.file("share/afeis"));
  EXPECT_EQ(choose_data_dir(nullptr, prefix.file("app/afeis"), "/src"), "/src");  // a build tree's app/
  EXPECT_EQ(choose_data_dir(nullptr, "", "/src"), "/src");                         // /proc/self/exe unknown
}

TEST(DataDirTest, ThisTestRunsFromTheBuildTreeSoItIsTheSourceTreeUnlessTheEnvironmentSaysOtherwise) {
  const char* old = std::getenv("AFEIS_DATA_DIR");
  const std::string saved = old != nullptr ? old : "";
  ::unsetenv("AFEIS_DATA_DIR");
  EXPECT_EQ(data_dir(), AFEIS_SOURCE_DIR);
  EXPECT_EQ(data_path("models/gestures.afm"), std::string(AFEIS_SOURCE_DIR) + "/models/gestures.afm");
  ::setenv("AFEIS_DATA_DIR", "/opt/afeis-data", 1);
  EXPECT_EQ(data_path("keymaps/field"), "/opt/afeis-data/keymaps/field");
  if (old != nullptr) ::setenv("AFEIS_DATA_DIR", saved.c_str(), 1);
  else ::unsetenv("AFEIS_DATA_DIR");
}

}  // namespace
}  // namespace afeis
