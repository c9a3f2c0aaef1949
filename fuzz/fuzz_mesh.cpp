// Mesh import (sim/mesh.h): the first byte picks the extension, the rest is the file. loadMesh
// runs assimp in a bounded child process, so whatever assimp does must come back as
// vantage::Error.
#include "fuzz_common.h"
#include "vantage/core/error.h"
#include "vantage/sim/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* kExtensions[] = {".ply", ".off", ".stl", ".obj"};
  const vantage::fuzz::TempFile file(data + 1, size - 1, kExtensions[data[0] % 4]);
  try {
    const vantage::sim::TriangleMesh mesh = vantage::sim::loadMesh(file.path());
    for (const auto& t : mesh.triangles)
      for (auto i : t)
        if (i >= mesh.vertices.size()) __builtin_trap();
  } catch (const vantage::Error&) {
  }
  return 0;
}
