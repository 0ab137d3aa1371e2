#include "render/models/gltf_accessor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "render/models/tiny_gltf_include.h"

#include "media/error.h"

namespace lapar::gltf {
namespace {

int componentSize(int component) {
  switch (component) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

int typeWidth(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4:
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

std::string typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "type " + std::to_string(type);
  }
}

std::string componentName(int component) {
  switch (component) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "byte";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "unsigned byte";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "unsigned short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "unsigned int";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "float";
    default: return "component type " + std::to_string(component);
  }
}

template <typename T>
std::string alternatives(const std::vector<int>& values, T name) {
  std::string out;
  for (int v : values) out += (out.empty() ? "" : " or ") + name(v);
  return out;
}

double readComponent(const unsigned char* p, int component) {
  switch (component) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t v; std::memcpy(&v, p, 1); return v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t v; std::memcpy(&v, p, 2); return v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; std::memcpy(&v, p, 2); return v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    default: { float v; std::memcpy(&v, p, 4); return v; }
  }
}

// The spec's normalized-integer mapping.
double normalize(double v, int component) {
  switch (component) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return std::max(v / 127.0, -1.0);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return v / 255.0;
    case TINYGLTF_COMPONENT_TYPE_SHORT: return std::max(v / 32767.0, -1.0);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return v / 65535.0;
    default: return v;
  }
}

}  // namespace

struct AccessorReader::Layout {
  const tinygltf::Accessor* accessor = nullptr;
  int width = 0;
  int component_size = 0;
};

AccessorReader::AccessorReader(const tinygltf::Model& model, std::string file,
                               size_t max_elements)
    : model_(model), file_(std::move(file)), max_elements_(max_elements) {}

void AccessorReader::fail(const std::string& path, const std::string& what) const {
  throw Error(file_ + ": " + path + ": " + what);
}

size_t AccessorReader::count(int accessor, const std::string& path) const {
  if (accessor < 0 || static_cast<size_t>(accessor) >= model_.accessors.size())
    fail(path, "accessor " + std::to_string(accessor) + " does not exist (the file has " +
                   std::to_string(model_.accessors.size()) + ")");
  return model_.accessors[accessor].count;
}

AccessorReader::Layout AccessorReader::layout(int index, const AccessorSpec& spec,
                                              const std::string& path) const {
  count(index, path);
  const tinygltf::Accessor& a = model_.accessors[index];
  const std::string self = "accessor " + std::to_string(index);
  const bool type_ok = std::find(spec.types.begin(), spec.types.end(), a.type) != spec.types.end();
  const bool component_ok = std::find(spec.components.begin(), spec.components.end(),
                                      a.componentType) != spec.components.end();
  if (!type_ok || !component_ok)
    fail(path, self + " holds " + typeName(a.type) + " of " + componentName(a.componentType) +
                   "; expected " + alternatives(spec.types, typeName) + " of " +
                   alternatives(spec.components, componentName));
  if (spec.normalized_integers && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT &&
      !a.normalized)
    fail(path, self + " holds " + componentName(a.componentType) +
                   " values that are not normalized; expected normalized integers or floats");
  if (a.count > max_elements_)
    fail("/accessors/" + std::to_string(index) + "/count",
         std::to_string(a.count) + " elements; lapar reads at most " +
             std::to_string(max_elements_));
  return {&a, typeWidth(a.type), componentSize(a.componentType)};
}

// Reads `count` elements of `width` components from a buffer view, every byte checked.
static void readView(const tinygltf::Model& model, const AccessorReader& reader, int view_index,
                     size_t offset, size_t count, int width, int component,
                     const std::string& path, double* out) {
  if (view_index < 0 || static_cast<size_t>(view_index) >= model.bufferViews.size())
    reader.fail(path, "buffer view " + std::to_string(view_index) + " does not exist (the file has " +
                          std::to_string(model.bufferViews.size()) + ")");
  const tinygltf::BufferView& view = model.bufferViews[view_index];
  const std::string view_path = "/bufferViews/" + std::to_string(view_index);
  if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model.buffers.size())
    reader.fail(view_path + "/buffer", "buffer " + std::to_string(view.buffer) + " does not exist");
  const std::vector<unsigned char>& data = model.buffers[view.buffer].data;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
    reader.fail(view_path, "bytes " + std::to_string(view.byteOffset) + ".." +
                               std::to_string(view.byteOffset + view.byteLength) + " of buffer " +
                               std::to_string(view.buffer) + ", which has " +
                               std::to_string(data.size()));
  const size_t element = static_cast<size_t>(width) * componentSize(component);
  const size_t stride = view.byteStride ? view.byteStride : element;
  if (stride < element)
    reader.fail(view_path + "/byteStride", "stride " + std::to_string(stride) +
                                               " is less than the element's " +
                                               std::to_string(element) + " bytes");
  if (count == 0) return;
  const size_t limit = view.byteLength;
  const bool fits = offset <= limit && element <= limit - offset &&
                    (count - 1) <= (limit - offset - element) / stride;
  if (!fits)
    reader.fail(path, std::to_string(count) + " elements of " + std::to_string(element) +
                          " bytes from byte " + std::to_string(offset) + " do not fit in buffer view " +
                          std::to_string(view_index) + " (" + std::to_string(limit) + " bytes)");
  const unsigned char* base = data.data() + view.byteOffset + offset;
  const int size = componentSize(component);
  for (size_t i = 0; i < count; ++i)
    for (int c = 0; c < width; ++c)
      out[i * width + c] = readComponent(base + i * stride + c * size, component);
}

std::vector<double> AccessorReader::raw(int index, const AccessorSpec& spec,
                                        const std::string& path, int* width) const {
  const Layout l = layout(index, spec, path);
  const tinygltf::Accessor& a = *l.accessor;
  const std::string self = "/accessors/" + std::to_string(index);
  std::vector<double> out(a.count * l.width, 0.0);
  if (a.bufferView >= 0)
    readView(model_, *this, a.bufferView, a.byteOffset, a.count, l.width, a.componentType,
             self, out.data());
  if (a.sparse.isSparse) {
    const size_t n = a.sparse.count > 0 ? static_cast<size_t>(a.sparse.count) : 0;
    if (n == 0 || n > a.count)
      fail(self + "/sparse/count", std::to_string(a.sparse.count) + " substitutions for " +
                                       std::to_string(a.count) + " elements");
    const int index_component = a.sparse.indices.componentType;
    if (index_component != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        index_component != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        index_component != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(self + "/sparse/indices/componentType", "expected an unsigned integer type");
    std::vector<double> where(n), values(n * l.width);
    readView(model_, *this, a.sparse.indices.bufferView, std::max(0, a.sparse.indices.byteOffset),
             n, 1, index_component, self + "/sparse/indices", where.data());
    readView(model_, *this, a.sparse.values.bufferView, std::max(0, a.sparse.values.byteOffset),
             n, l.width, a.componentType, self + "/sparse/values", values.data());
    for (size_t k = 0; k < n; ++k) {
      if (where[k] >= static_cast<double>(a.count))
        fail(self + "/sparse/indices", "index " + std::to_string(static_cast<uint64_t>(where[k])) +
                                           " but the accessor has " + std::to_string(a.count) +
                                           " elements");
      std::copy_n(&values[k * l.width], l.width, &out[static_cast<size_t>(where[k]) * l.width]);
    }
  }
  if (a.normalized)
    for (double& v : out) v = normalize(v, a.componentType);
  if (width) *width = l.width;
  return out;
}

std::vector<float> AccessorReader::floats(int index, const AccessorSpec& spec,
                                          const std::string& path, int* width) const {
  const std::vector<double> values = raw(index, spec, path, width);
  std::vector<float> out(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i]))
      fail("/accessors/" + std::to_string(index), "element " + std::to_string(i) +
                                                       " is not a finite number");
    out[i] = static_cast<float>(values[i]);
  }
  return out;
}

std::vector<uint32_t> AccessorReader::integers(int index, const AccessorSpec& spec,
                                               const std::string& path, int* width) const {
  const std::vector<double> values = raw(index, spec, path, width);
  std::vector<uint32_t> out(values.size());
  for (size_t i = 0; i < values.size(); ++i) out[i] = static_cast<uint32_t>(values[i]);
  return out;
}

}  // namespace lapar::gltf
