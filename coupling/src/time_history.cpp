#include "swirl/coupling/time_history.hpp"

#include "swirl/coupling/errors.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace swirl {
namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

int TimeHistory::column(const std::string& name, const std::string& origin) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw InputError(fmt::format("{}: no column '{}' (columns: {})", origin, name, list));
}

TimeHistory read_csv(const std::string& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw InputError(fmt::format("{}: is a folder, not a CSV file", file));
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the file", file));
  TimeHistory h;
  std::vector<std::vector<double>> rows;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find('\0') != std::string::npos)
      throw InputError(fmt::format("{}:{}: not a text file", file, lineno));
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<std::string> cells = split(t);
    if (h.names.empty()) {
      for (auto& c : cells) {
        // a quoted name ("time_s", as some tools write every field) is the name
        if (c.size() >= 2 && c.front() == '"' && c.back() == '"') c = c.substr(1, c.size() - 2);
        if (c.empty()) throw InputError(fmt::format("{}:{}: empty column name in the header", file, lineno));
      }
      for (std::size_t a = 0; a < cells.size(); ++a)
        for (std::size_t b = 0; b < a; ++b)
          if (cells[a] == cells[b])
            throw InputError(fmt::format("{}:{}: the header names column '{}' twice", file, lineno, cells[a]));
      h.names = cells;
      continue;
    }
    if (cells.size() != h.names.size())
      throw InputError(fmt::format("{}:{}: {} values, but the header has {} columns", file, lineno,
                                   cells.size(), h.names.size()));
    std::vector<double> r;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      errno = 0;
      char* end = nullptr;
      const double x = std::strtod(cells[i].c_str(), &end);
      if (cells[i].empty() || end != cells[i].c_str() + cells[i].size() || errno == ERANGE)
        throw InputError(fmt::format("{}:{}: column '{}': '{}' is not a number", file, lineno, h.names[i], cells[i]));
      if (!std::isfinite(x))
        throw InputError(fmt::format("{}:{}: column '{}': non-finite value '{}'", file, lineno, h.names[i], cells[i]));
      r.push_back(x);
    }
    rows.push_back(std::move(r));
  }
  if (h.names.empty()) throw InputError(fmt::format("{}: the file is empty", file));
  if (rows.empty()) throw InputError(fmt::format("{}: the file has a header but no data", file));
  h.data.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(h.names.size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < h.names.size(); ++j)
      h.data(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
  return h;
}

double uniform_step(const Eigen::VectorXd& t, const std::string& origin) {
  const Eigen::Index n = t.size();
  if (n < 2) throw InputError(fmt::format("{}: fewer than 2 samples", origin));
  for (Eigen::Index k = 1; k < n; ++k)
    if (!(t(k) > t(k - 1)))
      throw InputError(fmt::format("{}: the time column is not strictly increasing at sample {} "
                                   "(t = {} after {})", origin, k + 1, t(k), t(k - 1)));
  const double dt = (t(n - 1) - t(0)) / static_cast<double>(n - 1);
  for (Eigen::Index k = 1; k < n; ++k) {
    const double step = t(k) - t(k - 1);
    if (std::fabs(step - dt) > 0.01 * dt)
      throw InputError(fmt::format("{}: the time column is not uniformly sampled: step {} is {} s "
                                   "but the mean step is {} s (more than 1 % apart)", origin, k, step, dt));
  }
  return dt;
}

}  // namespace swirl
