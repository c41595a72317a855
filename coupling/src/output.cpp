#include "swirl/coupling/output.hpp"

#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/version.hpp"
#include "swirl/multibody/simbody_info.hpp"

#include <fmt/format.h>

#include <omp.h>

#include <fstream>
#include <regex>
#include <system_error>
#include <unistd.h>

#include <sys/stat.h>

namespace swirl::output {

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  std::error_code ec;
  if (path.has_parent_path()) {
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec) throw RunError(fmt::format("cannot create the folder {}: {}", path.parent_path().string(), ec.message()));
  }
  const std::filesystem::path tmp = path.string() + fmt::format(".tmp{}", static_cast<long>(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << content;
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      throw RunError(fmt::format("cannot write {}", path.string()));
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw RunError(fmt::format("cannot write {}: {}", path.string(), ec.message()));
  }
}

void clear_vtk_snapshots(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  const fs::path vtk = dir / "vtk";
  std::error_code ec;
  if (!fs::is_directory(vtk, ec)) return;
  // the names vtk.cpp writes (steps of six digits or more); nothing else in the folder
  static const std::regex snapshot("(propeller[0-9]+_)?(surface|wake|particles|blades|structure)_[0-9]{6,}\\.vtk");
  for (const auto& e : fs::directory_iterator(vtk, ec)) {
    if (!e.is_regular_file(ec) || !std::regex_match(e.path().filename().string(), snapshot)) continue;
    if (!fs::remove(e.path(), ec) && ec)
      throw RunError(fmt::format("cannot remove the earlier snapshot {}: {}", e.path().string(), ec.message()));
  }
  if (fs::is_empty(vtk, ec)) fs::remove(vtk, ec);
}

std::string build_id() {
  const std::string commit = git_commit();
  std::string id = fmt::format("{} (commit {})", version(), commit);
  if (commit == "unknown" || commit.ends_with("-dirty")) {
    std::error_code ec;
    const auto t = std::filesystem::last_write_time("/proc/self/exe", ec);
    id += ec ? std::string(", executable time unknown")
             : fmt::format(", executable of {}", t.time_since_epoch().count());
  }
  return id;
}

nlohmann::json run_json(const caseio::Case& c, const RunInfo& info) {
  nlohmann::json j;
  j["swirl_version"] = version();
  j["git_commit"] = git_commit();
  j["build"] = build_id();
  j["simbody_version"] = multibody::simbody_version();
  j["case_file"] = c.file();
  j["command_line"] = info.command_line;
  j["threads"] = info.threads > 0 ? info.threads : omp_get_max_threads();
  j["wall_time_s"] = info.wall_time_s;
  j["case"] = c.to_json();
  for (const auto& [k, v] : info.extra.items()) j[k] = v;
  return j;
}

void write_run_json(const std::filesystem::path& dir, const caseio::Case& c, const RunInfo& info) {
  write_file_atomic(dir / "run.json", run_json(c, info).dump(2) + "\n");
}

std::optional<std::filesystem::file_time_type> earlier_run_json(const std::filesystem::path& dir) {
  std::error_code ec;
  const auto t = std::filesystem::last_write_time(dir / "run.json", ec);
  if (ec) return std::nullopt;
  return t;
}

namespace {

std::optional<ResultFile> identity(const std::filesystem::path& f, const std::string& name) {
  struct stat st {};
  if (::stat(f.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  ResultFile r;
  r.name = name;
  r.inode = static_cast<long long>(st.st_ino);
  r.size = static_cast<long long>(st.st_size);
  r.mtime_ns = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  return r;
}

}  // namespace

std::vector<ResultFile> earlier_results(const std::filesystem::path& dir, const std::vector<std::string>& names) {
  std::vector<ResultFile> out;
  for (const auto& n : names)
    if (auto r = identity(dir / n, n)) out.push_back(*r);
  return out;
}

std::vector<std::string> remove_earlier_results(const std::filesystem::path& dir, const std::vector<ResultFile>& earlier) {
  std::vector<std::string> removed;
  for (const auto& e : earlier) {
    const auto now = identity(dir / e.name, e.name);
    if (!now || now->inode != e.inode || now->size != e.size || now->mtime_ns != e.mtime_ns) continue;  // rewritten
    std::error_code ec;
    if (std::filesystem::remove(dir / e.name, ec) && !ec) removed.push_back(e.name);
  }
  return removed;
}

bool replace_stale_run_json(const std::filesystem::path& dir, const nlohmann::json& the_case,
                            std::optional<std::filesystem::file_time_type> earlier,
                            const std::vector<std::string>& removed) {
  try {
    if (!earlier) return false;
    const std::filesystem::path json = dir / "run.json";
    std::error_code ec;
    const auto written = std::filesystem::last_write_time(json, ec);
    if (ec || written != *earlier) return false;  // gone, or written by this run
    nlohmann::json j;
    j["status"] = "failed before its first output";
    j["note"] = "this run failed (exit 1, the message on stderr) before writing its run.json; the earlier run's "
                "results it would have replaced were removed (removed_earlier_results); other files in this folder "
                "may be an earlier run's";
    j["removed_earlier_results"] = removed;
    j["swirl_version"] = version();
    j["case"] = the_case;
    write_file_atomic(json, j.dump(2) + "\n");
    return true;
  } catch (...) {
    return false;
  }
}

}  // namespace swirl::output
