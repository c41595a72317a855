#pragma once
// Output files: written whole or not at all (a temporary file renamed into place), and the
// run.json that makes every output folder reproducible.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace swirl::caseio {
class Case;
}

namespace swirl::output {

/// Writes `content` to `path` through a temporary file in the same folder, then renames it.
/// Creates the folder. Throws RunError when the file cannot be written.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Everything run.json records beside the resolved case.
struct RunInfo {
  std::string command_line;
  int threads = 0;  ///< 0: the OpenMP thread count in force
  double wall_time_s = 0.0;
  nlohmann::json extra = nlohmann::json::object();  ///< command-specific facts
};

/// The run.json document: resolved case, version, git commit, dependencies, command line,
/// thread count and wall time.
nlohmann::json run_json(const caseio::Case& c, const RunInfo& info);

void write_run_json(const std::filesystem::path& dir, const caseio::Case& c, const RunInfo& info);

}  // namespace swirl::output
