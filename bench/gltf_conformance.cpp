// gltf_conformance: loads every model of the shared glTF conformance set (its index.json) with
// lapar's loader and compares with what each is expected to do: sample models and the Asset
// Generator's positive models must load, its "should fail to load" ones must be refused; the
// validator's files must be refused or loaded without harm (lapar checks what drawing needs,
// not all of the spec; an ASan build of this tool checks "without harm"). Prints one line per
// mismatch, then a table per set; --json writes the table and a run header as JSON.
//   gltf_conformance [--root ../shared/data/gltf-samples] [--verbose] [--json F [--commit HASH]]
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "bench/run_info.h"
#include "media/error.h"
#include "render/models/gltf_model.h"

namespace {

struct Tally {
  int files = 0, loaded = 0, refused = 0, mismatched = 0;
  double ms = 0;
};

// The validator's "valid" files are informational: some use what tinygltf cannot read (buffers
// without a uri, http URIs), which lapar refuses with tinygltf's reason.
bool mustLoad(const std::string& expect) { return expect == "load"; }
bool mustFail(const std::string& expect) { return expect == "should-fail-to-load"; }

}  // namespace

int main(int argc, char** argv) {
  std::string root = "../shared/data/gltf-samples";
  std::string json_path, commit;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--root" && i + 1 < argc) root = argv[++i];
    else if (a == "--verbose") verbose = true;
    else if (a == "--json" && i + 1 < argc) json_path = argv[++i];
    else if (a == "--commit" && i + 1 < argc) commit = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: gltf_conformance [--root DIR] [--verbose] [--json F [--commit HASH]]\n");
      return 2;
    }
  }
  nlohmann::json doc = {{"program", "gltf_conformance"},
                        {"run", lapar::runInfo(argc, argv, commit)},
                        {"rows", nlohmann::json::array()}};
  std::ifstream in(root + "/index.json");
  if (!in) { std::fprintf(stderr, "%s/index.json: cannot open\n", root.c_str()); return 1; }
  const nlohmann::json index = nlohmann::json::parse(in);
  std::map<std::string, Tally> sets;
  for (const auto& entry : index) {
    const std::string set = entry["set"], path = entry["path"];
    const std::string expect = entry["expect"];
    Tally& t = sets[set + " (" + expect.substr(0, expect.find(' ')) + ")"];
    ++t.files;
    std::string error;
    const auto start = std::chrono::steady_clock::now();
    try {
      const lapar::ModelAsset model = lapar::loadModel(root + "/" + path);
      ++t.loaded;
      if (verbose)
        std::printf("ok      %s: %zu nodes, %zu triangles, %zu images\n", path.c_str(),
                    model.nodes.size(), model.triangleCount(), model.images.size());
    } catch (const lapar::Error& e) {
      ++t.refused;
      error = e.what();
      if (verbose) std::printf("refused %s\n", error.c_str());
    }
    t.ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const bool loaded = error.empty();
    if ((mustLoad(expect) && !loaded) || (mustFail(expect) && loaded)) {
      ++t.mismatched;
      std::printf("MISMATCH %s (expected %s): %s\n", path.c_str(), expect.c_str(),
                  loaded ? "loaded" : error.c_str());
    }
  }
  std::printf("\n| set (expected) | files | loaded | refused | mismatches | ms per file |\n");
  std::printf("|---|---|---|---|---|---|\n");
  int mismatches = 0;
  for (const auto& [name, t] : sets) {
    std::printf("| %s | %d | %d | %d | %d | %.1f |\n", name.c_str(), t.files, t.loaded, t.refused,
                t.mismatched, t.ms / t.files);
    mismatches += t.mismatched;
    doc["rows"].push_back({{"set", name}, {"files", t.files}, {"loaded", t.loaded},
                           {"refused", t.refused}, {"mismatches", t.mismatched},
                           {"ms_per_file", t.ms / t.files}});
  }
  if (!json_path.empty()) {
    try {
      lapar::writeJsonFile(json_path, doc);
    } catch (const lapar::Error& e) {
      std::fprintf(stderr, "gltf_conformance: %s\n", e.what());
      return 1;
    }
  }
  return mismatches == 0 ? 0 : 1;
}
