#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "vantage_test/temp_dir.h"
#include "vantage/core/atomic_file.h"
#include "vantage/core/error.h"
#include "vantage/core/ply.h"

namespace fs = std::filesystem;

namespace {
fs::path tempDir(const std::string& name) { return vantage::test::tempDir("vantage_test", name); }
}  // namespace

TEST(AtomicFile, WritesAndLeavesNoTemporary) {
  const auto dir = tempDir("atomic");
  vantage::writeFileAtomic(dir / "sub" / "a.txt", "hello");
  std::ifstream in(dir / "sub" / "a.txt");
  std::string s;
  in >> s;
  EXPECT_EQ(s, "hello");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "sub")) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(AtomicFile, FailedWriteLeavesNothing) {
  const auto dir = tempDir("atomic_fail");
  EXPECT_THROW(vantage::writeStreamAtomic(dir / "b.txt",
                                          [](std::ostream& out) {
                                            out << "partial";
                                            throw vantage::Error("boom");
                                          }),
               vantage::Error);
  EXPECT_FALSE(fs::exists(dir / "b.txt"));
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Ply, RoundTripBinary) {
  const auto dir = tempDir("ply");
  vantage::PointCloud pts = {{0.f, 1.f, 2.f}, {-1.5f, 0.25f, 3.f}};
  vantage::writePointCloudPly(dir / "c.ply", pts, {{{255, 0, 0}}, {{0, 255, 0}}});
  const auto back = vantage::readPointCloudPly(dir / "c.ply");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1], pts[1]);
}

TEST(Ply, ReadsAscii) {
  const auto dir = tempDir("ply_ascii");
  std::ofstream(dir / "a.ply") << "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
                                  "property double z\nproperty uchar red\nend_header\n1 2 3 9\n4 5 6 9\n";
  const auto back = vantage::readPointCloudPly(dir / "a.ply");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_FLOAT_EQ(back[1].z(), 6.f);
}

TEST(Ply, TruncatedFileIsAnError) {
  const auto dir = tempDir("ply_bad");
  std::ofstream(dir / "t.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                  "property float z\nend_header\n1 2 3\n";
  try {
    vantage::readPointCloudPly(dir / "t.ply");
    FAIL();
  } catch (const vantage::Error& e) {
    EXPECT_NE(std::string(e.what()).find("1 of 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(vantage::readPointCloudPly(dir / "missing.ply"), vantage::Error);
}
