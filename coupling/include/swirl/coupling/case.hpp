#pragma once
// A case file, read, checked against the schema (schema.hpp) and resolved: every default filled
// in. The resolved case is immutable; later stages read it by dotted path ("flow.speed",
// "propellers.0.radius") and report their own input errors through error(path, ...), which names
// the file, line and key.
#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace swirl::caseio {

using Row = std::vector<double>;
using Value = std::variant<double, long long, bool, std::string, std::vector<double>,
                           std::vector<Row>, std::vector<std::string>>;

class Case {
public:
  /// Reads, overrides (each "key.path=value") and validates. Throws InputError.
  static Case load(const std::string& file, const std::vector<std::string>& overrides = {});

  /// The same from YAML text (`origin` names it in messages).
  static Case parse(const std::string& text, const std::string& origin,
                    const std::vector<std::string>& overrides = {});

  bool has(std::string_view path) const;          ///< value given or defaulted, or section present
  bool given(std::string_view path) const;        ///< written in the file or by --set (not a default)
  std::size_t count(std::string_view list_path) const;  ///< items in a list (0 when absent)

  double real(std::string_view path) const;
  double radians(std::string_view path) const;    ///< a "deg" option, converted
  long long integer(std::string_view path) const;
  bool boolean(std::string_view path) const;
  const std::string& text(std::string_view path) const;   ///< Text and Choice
  const std::vector<double>& reals(std::string_view path) const;
  const std::vector<std::string>& texts(std::string_view path) const;
  /// Table, or RealOrTable (a constant c reads as [[0, c], [1, c]]).
  std::vector<Row> table(std::string_view path) const;
  /// RealOrChoice: true when the value is the named choice.
  bool is_choice(std::string_view path, std::string_view choice) const;

  /// "FILE:LINE: key 'path'" (or the --set that gave it), for messages of later stages.
  std::string where(std::string_view path) const;
  /// An InputError naming where `path` was given.
  [[noreturn]] void fail(std::string_view path, const std::string& message) const;

  /// The resolved case (every default filled in) as JSON, for run.json.
  nlohmann::json to_json() const;

  const std::string& file() const { return file_; }
  const std::string& name() const { return text("case"); }

private:
  const Value& value(std::string_view path) const;
  friend class Resolver;
  std::string file_;
  std::map<std::string, Value, std::less<>> values_;
  std::map<std::string, std::size_t, std::less<>> lists_;
  std::map<std::string, bool, std::less<>> sections_;
  std::map<std::string, std::string, std::less<>> where_;
  std::map<std::string, bool, std::less<>> given_;
};

/// Levenshtein distance, for "did you mean".
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace swirl::caseio
