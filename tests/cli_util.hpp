#pragma once
// Runs the swirl program as a user would and captures what it prints.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace swirl_test {

struct Output {
  int code = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh empty folder under the build tree, one per name.
inline std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::path(SWIRL_BINARY_DIR) / "test-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Runs `swirl ARGS` (ARGS already shell-quoted) with stdout/stderr captured.
inline Output run_swirl(const std::string& args, const std::filesystem::path& dir) {
  const auto o = dir / "stdout.txt", e = dir / "stderr.txt";
  const std::string cmd = std::string("'") + SWIRL_EXE + "' " + args + " >'" + o.string() + "' 2>'" + e.string() + "'";
  const int status = std::system(cmd.c_str());
  Output r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

inline std::string quote(const std::string& s) { return "'" + s + "'"; }

}  // namespace swirl_test
