#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "vantage/core/paths.h"

namespace fs = std::filesystem;

namespace {

/// Sets an environment variable for one scope, restoring the old value after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    if (value)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (had_)
      ::setenv(name_, old_.c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

}  // namespace

TEST(Paths, DataDirIsFoundFromTheLibraryNotTheSourceTree) {
  ScopedEnv env("VANTAGE_DATA_DIR", nullptr);
  const fs::path data = vantage::dataDir();
  // <build>/lib/../share/vantage/data: a path of the build tree, whose link leads to the robots.
  EXPECT_EQ(data.filename(), "data");
  EXPECT_EQ(data.parent_path().filename(), "vantage");
  EXPECT_EQ(data.parent_path().parent_path().filename(), "share");
  EXPECT_TRUE(fs::is_regular_file(data / "robots" / "mobile_manipulator.urdf"));
  EXPECT_TRUE(fs::equivalent(data / "robots", fs::path(VANTAGE_SOURCE_DIR) / "data" / "robots"));
  // Not a path into the source tree (only the link in the build tree leads there).
  const std::string source = fs::weakly_canonical(VANTAGE_SOURCE_DIR).string();
  EXPECT_NE(data.string().rfind(source + "/data", 0), 0u);
}

TEST(Paths, EnvironmentOverridesTheDataDir) {
  ScopedEnv env("VANTAGE_DATA_DIR", "/somewhere/data");
  EXPECT_EQ(vantage::dataDir(), fs::path("/somewhere/data"));
}

TEST(Paths, VersionIsTheProjectVersion) {
  const std::string v = vantage::version();
  ASSERT_FALSE(v.empty());
  EXPECT_EQ(std::count(v.begin(), v.end(), '.'), 2) << v;
}
