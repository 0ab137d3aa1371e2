#pragma once
// GltfBuilder: writes small glTF 2.0 files for tests (JSON + one .bin, or one .glb), so each test
// states its model in a few lines and can then break exactly one thing in it.

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lapar::test {

class GltfBuilder {
 public:
  using Json = nlohmann::json;

  GltfBuilder() {
    json["asset"] = {{"version", "2.0"}};
    json["buffers"] = Json::array();
    json["bufferViews"] = Json::array();
    json["accessors"] = Json::array();
  }

  // Appends raw values as a buffer view + accessor; returns the accessor index.
  template <typename T>
  int accessor(const std::vector<T>& values, const char* type, int component, int width,
               bool normalized = false) {
    align();
    const size_t offset = bin.size();
    bin.resize(offset + values.size() * sizeof(T));
    std::memcpy(bin.data() + offset, values.data(), values.size() * sizeof(T));
    json["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}});
    Json a = {{"bufferView", json["bufferViews"].size() - 1},
              {"componentType", component},
              {"count", values.size() / width},
              {"type", type}};
    if (normalized) a["normalized"] = true;
    json["accessors"].push_back(a);
    return static_cast<int>(json["accessors"].size() - 1);
  }
  int floats(const std::vector<float>& v, const char* type, int width) {
    return accessor(v, type, 5126, width);
  }
  int indices(const std::vector<uint16_t>& v) { return accessor(v, "SCALAR", 5123, 1); }

  // One mesh with one primitive, one node showing it, one scene.
  void triangleMesh(const std::vector<float>& positions, const std::vector<uint16_t>& index_list,
                    int mode = 4) {
    Json primitive = {{"attributes", {{"POSITION", floats(positions, "VEC3", 3)}}}, {"mode", mode}};
    if (!index_list.empty()) primitive["indices"] = indices(index_list);
    json["meshes"] = {{{"primitives", {primitive}}}};
    json["nodes"] = {{{"mesh", 0}}};
    json["scenes"] = {{{"nodes", {0}}}};
    json["scene"] = 0;
  }

  Json& primitive() { return json["meshes"][0]["primitives"][0]; }

  // model.gltf + model.bin in `dir`; returns the .gltf path.
  std::filesystem::path writeGltf(const std::filesystem::path& dir, const std::string& name = "model") {
    std::filesystem::create_directories(dir);
    finishBuffer(name + ".bin");
    std::ofstream(dir / (name + ".bin"), std::ios::binary)
        .write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
    std::ofstream(dir / (name + ".gltf")) << json.dump(1);
    return dir / (name + ".gltf");
  }

  // The .glb bytes: header, JSON chunk, BIN chunk.
  std::string glb() {
    finishBuffer("");
    std::string text = json.dump();
    while (text.size() % 4) text += ' ';
    align();
    std::string out;
    auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    out += "glTF";
    u32(2);
    u32(static_cast<uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
    u32(static_cast<uint32_t>(text.size()));
    u32(0x4E4F534A);  // JSON
    out += text;
    u32(static_cast<uint32_t>(bin.size()));
    u32(0x004E4942);  // BIN
    out.append(reinterpret_cast<const char*>(bin.data()), bin.size());
    return out;
  }

  Json json;
  std::vector<uint8_t> bin;

 private:
  void align() {
    while (bin.size() % 4) bin.push_back(0);
  }
  void finishBuffer(const std::string& uri) {
    Json buffer = {{"byteLength", bin.size()}};
    if (!uri.empty()) buffer["uri"] = uri;
    json["buffers"] = {buffer};
  }
};

}  // namespace lapar::test
