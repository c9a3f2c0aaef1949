// Damaged OctoMap files (issue 14): a truncated, bit-flipped or inconsistent .ot/.bt is an error
// naming the file, quickly, never a partial model or a runaway load.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "vantage_test/temp_dir.h"
#include "vantage/core/error.h"
#include "vantage/map/partial_model.h"

namespace vantage::map {
namespace {

std::filesystem::path freshDir(const std::string& name) { return vantage::test::tempDir("vantage_octree_files", name); }

std::string readAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeAll(const std::filesystem::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

/// A model with some free and occupied voxels, saved as m.ot and m.bt in `dir`.
void saveModel(const std::filesystem::path& dir) {
  PartialModel m(MapConfig{});
  PointCloud end;
  std::vector<std::uint8_t> hit;
  for (int i = 0; i < 400; ++i) {
    end.emplace_back(0.3f * std::cos(i * 0.05f), 0.3f * std::sin(i * 0.05f), 0.5f + 0.001f * i);
    hit.push_back(i % 3 != 0);
  }
  m.integrate(Vec3(0, 0, 0.7), end, hit);
  m.save(dir / "m.ot");
  m.save(dir / "m.bt");
}

void expectError(const std::filesystem::path& p, const std::string& also) {
  const auto start = std::chrono::steady_clock::now();
  try {
    (void)PartialModel::load(p, MapConfig{});
    ADD_FAILURE() << "no error for " << p;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(also), std::string::npos) << msg;
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
}

TEST(OctreeFiles, IntactFilesLoad) {
  const auto dir = freshDir("intact");
  saveModel(dir);
  EXPECT_NO_THROW((void)PartialModel::load(dir / "m.ot", MapConfig{}));
  EXPECT_NO_THROW((void)PartialModel::load(dir / "m.bt", MapConfig{}));
  std::filesystem::remove_all(dir);
}

TEST(OctreeFiles, HalfTruncatedIsAnError) {
  const auto dir = freshDir("half");
  saveModel(dir);
  for (const char* name : {"m.ot", "m.bt"}) {
    const std::string full = readAll(dir / name);
    const auto cut = dir / (std::string("half-") + name);
    writeAll(cut, full.substr(0, full.size() / 2 + 40));
    expectError(cut, "truncated");
    writeAll(cut, full.substr(0, full.size() - 1));  // one byte short
    expectError(cut, "");
    writeAll(cut, full + "x");  // one byte extra
    expectError(cut, "");
  }
  std::filesystem::remove_all(dir);
}

TEST(OctreeFiles, DeclaredNodeCountMustMatch) {
  const auto dir = freshDir("count");
  saveModel(dir);
  for (const char* name : {"m.ot", "m.bt"}) {
    std::string text = readAll(dir / name);
    const auto at = text.find("\nsize ");
    ASSERT_NE(at, std::string::npos);
    const auto end = text.find('\n', at + 1);
    const std::size_t declared = std::stoul(text.substr(at + 6, end - at - 6));
    text.replace(at + 6, end - at - 6, std::to_string(declared + 1));
    writeAll(dir / (std::string("count-") + name), text);
    expectError(dir / (std::string("count-") + name), "nodes");
    text.replace(at + 6, text.find('\n', at + 1) - at - 6, "99999999999999");
    writeAll(dir / (std::string("count-") + name), text);
    expectError(dir / (std::string("count-") + name), "nodes");
  }
  std::filesystem::remove_all(dir);
}

TEST(OctreeFiles, BitFlipsAreErrorsOrConsistentModels) {
  const auto dir = freshDir("flip");
  saveModel(dir);
  std::mt19937 rng(5);
  for (const char* name : {"m.ot", "m.bt"}) {
    const std::string full = readAll(dir / name);
    const std::size_t data = full.find("\ndata\n") + 6;
    for (int trial = 0; trial < 40; ++trial) {
      std::string flipped = full;
      for (int k = 0; k < 4; ++k) flipped[data + rng() % (full.size() - data)] ^= static_cast<char>(1u << (rng() % 8));
      const auto p = dir / (std::string("flip-") + name);
      writeAll(p, flipped);
      const auto start = std::chrono::steady_clock::now();
      try {
        (void)PartialModel::load(p, MapConfig{}).counts();  // a flip of a value or a leaf code may leave a valid tree
      } catch (const Error&) {
      }
      EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(OctreeFiles, WrongTypeOrHeader) {
  const auto dir = freshDir("header");
  writeAll(dir / "color.ot", "# Octomap OcTree file\nid ColorOcTree\nsize 1\nres 0.02\ndata\n12345678");
  expectError(dir / "color.ot", "ColorOcTree");
  writeAll(dir / "nodata.bt", "# Octomap OcTree binary file\nid OcTree\nsize 1\nres 0.02\n");
  expectError(dir / "nodata.bt", "data");
  writeAll(dir / "nan.ot", "# Octomap OcTree file\nid OcTree\nsize 1\nres nan\ndata\n\0\0\0\0\0");
  expectError(dir / "nan.ot", "res");
  std::filesystem::remove_all(dir);
}

TEST(GridFiles, SizesThatWrapAreErrors) {
  const auto dir = freshDir("grid");
  std::string g = "VGRD";
  const std::uint32_t version = 1;
  const std::int32_t n[3] = {1 << 22, 1 << 22, 1 << 22};  // 2^66 cells: 0 modulo 2^64
  const double h[4] = {0, 0, 0, 0.02};
  g.append(reinterpret_cast<const char*>(&version), 4);
  g.append(reinterpret_cast<const char*>(n), 12);
  g.append(reinterpret_cast<const char*>(h), 32);
  writeAll(dir / "wrap.vgrd", g);
  EXPECT_THROW((void)readGridFile(dir / "wrap.vgrd"), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vantage::map
