// Untrusted mesh files (issue 14): every malformed file ends in a vantage::Error naming it,
// quickly, whatever assimp would do with it (crash, assert, loop, allocate without end).
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "vantage/core/error.h"
#include "vantage/sim/mesh.h"

namespace vantage::sim {
namespace {

class MeshRobustness : public ::testing::Test {
 protected:
  std::filesystem::path dir;
  void SetUp() override {
    dir = std::filesystem::temp_directory_path() /
          ("vantage_test_mesh_robust_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  void TearDown() override { std::filesystem::remove_all(dir); }
  std::filesystem::path write(const std::string& name, const std::string& bytes) {
    const auto path = dir / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  /// loadMesh(path) throws an Error naming the file (and `also`), within 10 s.
  void expectError(const std::filesystem::path& path, const std::string& also = "") {
    const auto start = std::chrono::steady_clock::now();
    try {
      (void)loadMesh(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
      EXPECT_NE(msg.find(also), std::string::npos) << msg;
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0) << path;
  }
};

const std::string kPlyHeader =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
const std::string kPlyVertices = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";

std::string binaryTetraPly(int faces_written) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
  const float v[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (int i = 0; i < faces_written; ++i) {
    s.push_back(3);
    s.append(reinterpret_cast<const char*>(f[i]), 12);
  }
  return s;
}

TEST_F(MeshRobustness, PlyFaceIndexOutOfRangeOrNegative) {
  expectError(write("big.ply", kPlyHeader + kPlyVertices + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 7\n"), "range");
  expectError(write("neg.ply", kPlyHeader + kPlyVertices + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 -1\n"), "range");
}

TEST_F(MeshRobustness, BinaryPlyWithRandomBodyOrTruncated) {
  std::string random = binaryTetraPly(0).substr(0, binaryTetraPly(0).find("end_header\n") + 11);
  std::uint32_t x = 12345;
  for (int i = 0; i < 4000; ++i) {
    x = x * 1664525u + 1013904223u;
    random.push_back(static_cast<char>(x >> 24));
  }
  expectError(write("random.ply", random));
  const std::string full = binaryTetraPly(4);
  EXPECT_EQ(loadMesh(write("ok.ply", full)).triangles.size(), 4u);
  expectError(write("half.ply", full.substr(0, full.size() - 20)), "truncated");
}

TEST_F(MeshRobustness, PlyCutInsideItsHeader) {
  expectError(write("cut.ply", kPlyHeader.substr(0, 60)), "end_header");
  expectError(write("cut2.ply", "ply\nformat ascii 1.0\nelement vertex 99999999999999999999\n"), "");
}

TEST_F(MeshRobustness, OffDeclaringMoreThanItHas) {
  expectError(write("few.off", "OFF\n100 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "declares 100 vertices");
  // Found by fuzz_mesh: an .off whose first line has no 'OFF' (the magic on a later line) was an
  // out-of-range substring, an internal error instead of bad input.
  expectError(write("late-magic.off", std::string("\x01\nFOFFOF\n3\n3\n")), "not an OFF file");
  // Found by fuzz_mesh under UBSan: a .ply that assimp turns into a mesh of no vertices was copied
  // with memcpy from a null pointer; now it is a clean error (the corpus replays it under UBSan).
  {
    std::ifstream in(std::string(VANTAGE_SOURCE_DIR) + "/fuzz/corpus/mesh/ply-no-vertices-ubsan", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 1u);  // fuzz_mesh's inputs: the first byte picks the extension (0: .ply)
    ASSERT_EQ(bytes[0], '\0');
    expectError(write("no-vertices.ply", bytes.substr(1)));
  }
  // assimp's test file invalid/OutOfMemory.off: 353,535,235,358 vertices in 309 bytes.
  expectError(write("OutOfMemory.off", "OFF\n353535235358 1 0\n" + std::string(280, '0') + "\n"), "353535235358");
  EXPECT_EQ(loadMesh(write("ok.off", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")).triangles.size(), 4u);
}

TEST_F(MeshRobustness, StlDeclaringMoreTrianglesThanItHas) {
  std::string stl(80, '\0');
  const std::uint32_t n = 1000000;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  stl.append(100, '\0');
  expectError(write("short.stl", stl), "1000000 triangles");
}

TEST_F(MeshRobustness, ObjWithBadIndices) {
  expectError(write("idx.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"));
}

TEST_F(MeshRobustness, ValidMeshesStillLoadWithTheirTransforms) {
  const TriangleMesh m = loadMesh(write("tetra.ply", kPlyHeader + kPlyVertices + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"));
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_NEAR(m.area(), 1.5 + std::sqrt(3.0) / 2.0, 1e-6);
  EXPECT_EQ(detail::importMeshInProcess(dir / "tetra.ply").triangles.size(), 4u);
  EXPECT_NEAR(objectSurfaceArea((dir / "tetra.ply").string(), 2.0, dir), 4.0 * m.area(), 1e-6);
}

TEST_F(MeshRobustness, NotRegularOrTooLarge) {
  expectError("/dev/zero", "not a regular file");
  expectError(dir, "not a regular file");
}

}  // namespace
}  // namespace vantage::sim
