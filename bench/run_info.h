#pragma once
// The "run" header of a bench program's --json output: how it was called, when (UTC), on which
// commit (given by the driving script) and on what machine (cores, CPU model, load average when
// the program started). bench/benchmarks_doc.py prints it beside each area's tables.
#include <unistd.h>

#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "media/error.h"

namespace lapar {

inline std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "unknown";
}

inline std::vector<double> loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::vector<double> load(3, 0.0);
  for (double& l : load) in >> l;
  return load;
}

inline std::string utcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

// Call at the start of main, before the work loads the machine.
inline nlohmann::json runInfo(int argc, char** argv, const std::string& commit) {
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  return {{"command", command},
          {"date_utc", utcNow()},
          {"commit", commit},
          {"machine",
           {{"nproc", sysconf(_SC_NPROCESSORS_ONLN)},
            {"cpu", cpuModel()},
            {"load_average_start", loadAverage()}}}};
}

inline void writeJsonFile(const std::string& path, const nlohmann::json& doc) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write the JSON results");
  out << doc.dump(1) << "\n";
  if (!out) throw Error(path + ": write failed");
}

}  // namespace lapar
