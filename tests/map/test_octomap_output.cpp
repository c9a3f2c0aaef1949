// OctoMap's reading and writing code prints progress (" done.", "Reading octree type OcTree",
// "Done (N nodes)") to stderr, part through std::cerr, part through fprintf; PartialModel's save
// and load keep it out of the output. gtest's CaptureStderr diverts file descriptor 2, so it sees
// both kinds of output, and what the capture writes through.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "vantage_test/temp_dir.h"
#include "vantage/core/error.h"
#include "vantage/map/detail/octomap_output.h"
#include "vantage/map/partial_model.h"

using namespace vantage;
using namespace vantage::map;
using testing::internal::CaptureStderr;
using testing::internal::CaptureStdout;
using testing::internal::GetCapturedStderr;
using testing::internal::GetCapturedStdout;

namespace {

std::filesystem::path tempDir(const std::string& name) { return vantage::test::tempDir("vantage_test_octomap_output", name); }

PartialModel someModel() {
  MapConfig c;
  c.resolution = 0.1;
  c.object_box = {Vec3(0, 0, 0), Vec3(0.3, 0.3, 0.3)};
  PartialModel m(c);
  PointCloud cloud{Vec3(0.25, 0.15, 0.15).cast<float>(), Vec3(0.25, 0.05, 0.25).cast<float>()};
  m.integrate(Vec3(-0.5, 0.15, 0.15), cloud, std::vector<std::uint8_t>(cloud.size(), 1));
  return m;
}

}  // namespace

TEST(OctomapOutput, SaveAndLoadPrintNothing) {
  const auto dir = tempDir("quiet");
  const PartialModel m = someModel();
  CaptureStdout();
  CaptureStderr();
  m.save(dir / "m.ot");
  m.save(dir / "m.bt");
  const PartialModel ot = PartialModel::load(dir / "m.ot", m.config());
  const PartialModel bt = PartialModel::load(dir / "m.bt", m.config());
  const std::string err = GetCapturedStderr();
  const std::string out = GetCapturedStdout();
  EXPECT_EQ(err, "");
  EXPECT_EQ(out, "");
  EXPECT_GT(std::filesystem::file_size(dir / "m.ot"), 0u);
  EXPECT_NEAR(ot.probability(Vec3(0.25, 0.15, 0.15)), m.probability(Vec3(0.25, 0.15, 0.15)), 1e-6);
  EXPECT_EQ(bt.counts().occupied, m.counts().occupied);
  std::filesystem::remove_all(dir);
}

// The files are checked before OctoMap reads them (PartialModel::load walks the header and every
// node), so a bad file is refused with Vantage's own reason, and OctoMap prints nothing.
TEST(OctomapOutput, ABadFileIsOneQuietErrorNamingIt) {
  const auto dir = tempDir("error");
  std::ofstream(dir / "junk.ot") << "# Octomap OcTree file\nid NoSuchTree\nsize 1\nres 0.1\ndata\n";
  std::ofstream(dir / "junk.bt") << "not a binary octree at all\n";
  CaptureStderr();
  std::string ot_message, bt_message;
  try {
    (void)PartialModel::load(dir / "junk.ot", MapConfig{});
  } catch (const Error& e) {
    ot_message = e.what();
  }
  try {
    (void)PartialModel::load(dir / "junk.bt", MapConfig{});
  } catch (const Error& e) {
    bt_message = e.what();
  }
  EXPECT_EQ(GetCapturedStderr(), "");
  EXPECT_NE(ot_message.find("junk.ot"), std::string::npos) << ot_message;
  EXPECT_NE(ot_message.find("'NoSuchTree'; an OcTree is required"), std::string::npos) << ot_message;
  EXPECT_NE(bt_message.find("junk.bt"), std::string::npos) << bt_message;
  EXPECT_NE(bt_message.find("not an OctoMap file"), std::string::npos) << bt_message;
  EXPECT_EQ(bt_message.find('\n'), std::string::npos) << bt_message;  // one line
  std::filesystem::remove_all(dir);
}

TEST(OctomapOutput, OtherOutputIsWrittenThroughAndStreamsAreRestoredAfterAThrow) {
  CaptureStderr();
  CaptureStdout();
  EXPECT_THROW(detail::quietOctomap([]() -> bool {
                 std::cerr << "Reading octree type OcTree" << std::endl;  // OctoMap's, through std::cerr
                 std::fprintf(stderr, " done.\n");                        // OctoMap's, through fprintf
                 std::fprintf(stderr, "another thread's line\n");         // not OctoMap's
                 std::cout << "a result" << std::endl;
                 throw Error("failed");
               }),
               Error);
  std::cerr << "after" << std::endl;  // the real stderr again
  std::fprintf(stderr, "after fprintf\n");
  const std::string out = GetCapturedStdout();
  EXPECT_EQ(GetCapturedStderr(), "another thread's line\nafter\nafter fprintf\n");
  EXPECT_EQ(out, "a result\n");
}

TEST(OctomapOutput, MessagesForTheCaller) {
  CaptureStderr();
  std::string messages;
  const int r = detail::quietOctomap(
      [] {
        std::fprintf(stderr, "Writing 12 nodes to output stream... done.\n");
        std::cerr << "ERROR: Filestream to x.ot not open, nothing written." << std::endl;
        return 7;
      },
      &messages);
  EXPECT_EQ(r, 7);
  EXPECT_EQ(GetCapturedStderr(), "");  // the caller has them
  EXPECT_EQ(messages, "ERROR: Filestream to x.ot not open, nothing written.\n");
  EXPECT_EQ(detail::octomapSaid(messages),
            " (OctoMap said: ERROR: Filestream to x.ot not open, nothing written.)");
  EXPECT_EQ(detail::octomapSaid(""), "");
}

TEST(OctomapOutput, ProgressLinesAreRecognised) {
  EXPECT_EQ(detail::withoutOctomapProgress(
                "Reading octree type OcTree\nDone (1234 nodes)\n done.\n"
                "Reading binary octree type OcTree\nwriting 5 nodes to binary file... done.\n"
                "WARNING: Output stream not \"good\" after writing tree\n"),
            "WARNING: Output stream not \"good\" after writing tree\n");
  EXPECT_EQ(detail::withoutOctomapProgress("Done (with something else)\n"), "Done (with something else)\n");
}
