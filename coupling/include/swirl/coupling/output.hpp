#pragma once
// Output files: written whole or not at all (a temporary file renamed into place), and the
// run.json that makes every output folder reproducible.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace swirl::caseio {
class Case;
}

namespace swirl::output {

/// Writes `content` to `path` through a temporary file in the same folder, then renames it.
/// Creates the folder. Throws RunError when the file cannot be written.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Removes an earlier run's VTK snapshots from `dir`/vtk (the names vtk.hpp writes: surface_,
/// wake_, particles_, blades_, structure_, optionally after propellerP_, then the step; nothing
/// else is touched, and the folder goes when it is left empty), so that a run's vtk/ holds its own
/// snapshots only, also when it writes none. Each run calls it when its time marching starts,
/// after every check of its input. Throws RunError when a snapshot cannot be removed.
void clear_vtk_snapshots(const std::filesystem::path& dir);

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

/// This build: "version (commit c)", and for a build of uncommitted changes (commit "…-dirty") or
/// outside git ("unknown") also the executable's modification time, so that two such builds
/// differ (run.json's `build`; swirl sweep keeps a finished speed only from the same build).
std::string build_id();

/// The modification time of the run.json in `dir` when a run starts (an earlier run's), if any.
std::optional<std::filesystem::file_time_type> earlier_run_json(const std::filesystem::path& dir);

/// After a run that failed (exit 1) before writing its own run.json: the earlier run's (`earlier`,
/// from earlier_run_json at the start, still unchanged) may say completed beside files that are
/// not this run's; it is replaced by one whose status says "failed before its first output", with
/// `the_case` (the resolved case of the failed run). A run.json the run wrote itself stays.
/// Returns whether it replaced one; never throws (the failure's own message matters more).
bool replace_stale_run_json(const std::filesystem::path& dir, const nlohmann::json& the_case,
                            std::optional<std::filesystem::file_time_type> earlier,
                            const std::vector<std::string>& removed = {});

/// A result file as a command finds it when it starts: the earlier run's, if any.
struct ResultFile {
  std::string name;
  long long inode = 0, size = 0, mtime_ns = 0;
};

/// The results a command owns (`names`, in `dir`) that exist when it starts.
std::vector<ResultFile> earlier_results(const std::filesystem::path& dir, const std::vector<std::string>& names);

/// After a command failed (exit 1): its results found at its start (`earlier`) that are still
/// the same files, unchanged (inode, size, modification time), are an earlier run's, which this
/// one would have replaced; they are removed so that they do not stand beside this failure (a
/// failed trim left the earlier trim.json of another speed). What the command wrote itself
/// stays. Returns the names removed; never throws.
std::vector<std::string> remove_earlier_results(const std::filesystem::path& dir, const std::vector<ResultFile>& earlier);

}  // namespace swirl::output
