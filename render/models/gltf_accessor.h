#pragma once
// Reading glTF accessors as floats or integers with every bound checked: buffer view and buffer
// indices, offsets, strides and counts against the bytes really there, component types and
// element types against what the caller accepts, sparse substitutions. Problems throw
// lapar::Error with the JSON path given by the caller.

#include <cstdint>
#include <string>
#include <vector>

namespace tinygltf {
class Model;
}

namespace lapar::gltf {

// tinygltf's TINYGLTF_TYPE_* / TINYGLTF_COMPONENT_TYPE_* values.
struct AccessorSpec {
  std::vector<int> types;       // e.g. {TINYGLTF_TYPE_VEC3}
  std::vector<int> components;  // e.g. {TINYGLTF_COMPONENT_TYPE_FLOAT}
  bool normalized_integers = false;       // integer components must be `normalized`
};

class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, std::string file, size_t max_elements);

  // The accessor's elements as floats (`width` per element: its type's component count;
  // normalized integers mapped to 0..1 / -1..1). `path` names where the index came from.
  std::vector<float> floats(int accessor, const AccessorSpec& spec, const std::string& path,
                            int* width = nullptr) const;
  // Integer scalars or vectors (indices, joints), unsigned components only.
  std::vector<uint32_t> integers(int accessor, const AccessorSpec& spec, const std::string& path,
                                 int* width = nullptr) const;
  size_t count(int accessor, const std::string& path) const;

  [[noreturn]] void fail(const std::string& path, const std::string& what) const;

 private:
  struct Layout;
  Layout layout(int accessor, const AccessorSpec& spec, const std::string& path) const;
  std::vector<double> raw(int accessor, const AccessorSpec& spec, const std::string& path,
                          int* width) const;
  const tinygltf::Model& model_;
  std::string file_;
  size_t max_elements_;
};

}  // namespace lapar::gltf
