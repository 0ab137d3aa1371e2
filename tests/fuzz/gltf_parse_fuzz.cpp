// libFuzzer target: any bytes as a .gltf or .glb -> parseModel, with no folder (external files
// refused) and limits small enough that a "huge count" is refused rather than allocated. Besides
// crashes and sanitizer reports it checks the contract: a model whose every index is in range,
// or a lapar::Error with a message.
//
//   lapar_gltf_parse_fuzz -max_total_time=30 -dict=tests/fuzz/gltf.dict CORPUS tests/fuzz/gltf_seeds
#include <cstdint>
#include <cstdlib>
#include <string>

#include "media/error.h"
#include "render/models/gltf_model.h"

namespace {

void checkModel(const lapar::ModelAsset& m) {
  for (const lapar::ModelMesh& mesh : m.meshes)
    for (const lapar::ModelPrimitive& p : mesh.primitives) {
      for (uint32_t i : p.indices)
        if (i >= p.vertexCount()) std::abort();
      if (p.material >= static_cast<int>(m.materials.size())) std::abort();
    }
  for (const lapar::ModelNode& n : m.nodes) {
    if (n.mesh >= static_cast<int>(m.meshes.size())) std::abort();
    for (int c : n.children)
      if (c < 0 || c >= static_cast<int>(m.nodes.size())) std::abort();
  }
  for (int r : m.roots)
    if (r < 0 || r >= static_cast<int>(m.nodes.size())) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  lapar::ModelLimits limits;
  limits.max_vertices = 1'000'000;
  limits.max_indices = 3'000'000;
  limits.max_image_pixels = 4'000'000;
  try {
    checkModel(lapar::parseModel(std::string(reinterpret_cast<const char*>(data), size),
                                 "fuzz.gltf", {}, limits));
  } catch (const lapar::Error& e) {
    if (std::string(e.what()).empty()) std::abort();
  }
  return 0;
}
