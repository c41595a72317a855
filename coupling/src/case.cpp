// Reading and validating case files against the one schema declaration (schema.cpp).
#include "swirl/coupling/case.hpp"

#include "swirl/aero/airfoil.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/schema.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include <unistd.h>

namespace swirl::caseio {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  if (!best.empty() && best_d <= limit) return fmt::format("did you mean '{}'?", best);
  return fmt::format("expected one of: {}", join(candidates));
}

std::string fmt_num(double x) { return fmt::format("{}", x); }

// The last component of a schema path, for listing sibling keys.
std::string leaf(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

}  // namespace

// Walks a YAML document against the schema and fills a Case.
class Resolver {
public:
  Resolver(Case& c, std::string origin) : c_(c), origin_(std::move(origin)) {}

  std::map<std::string, std::string> overrides;  // concrete path -> "--set a.b=v"

  void section(const YAML::Node& node, const std::string& schema_path, const std::string& path,
               const std::string& loc) {
    if (node && !node.IsNull() && !node.IsMap())
      fail(loc, path, "must be a section (a map of keys)");
    std::vector<const Option*> kids = children_of(schema_path);
    std::vector<std::string> names;
    for (const auto* k : kids) names.push_back(leaf(k->path));
    std::set<std::string> seen;
    if (node && node.IsMap()) {
      for (auto it = node.begin(); it != node.end(); ++it) {
        const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string("?");
        const std::string sub = path.empty() ? key : path + "." + key;
        const std::string kloc = where(sub, it->first);
        if (!it->first.IsScalar()) fail(kloc, path.empty() ? "(top level)" : path, "keys must be plain words");
        if (!seen.insert(key).second) fail(kloc, sub, "given twice");
        const std::string sub_schema = schema_path.empty() ? key : schema_path + "." + key;
        const Option* opt = find_option(sub_schema);
        if (!opt) {
          const std::string in = path.empty() ? "at the top level" : "in '" + path + "'";
          fail(kloc, sub, fmt::format("unknown key {}; {}", in, did_you_mean(key, names)));
        }
      }
    }
    for (const auto* opt : kids) {
      const std::string key = leaf(opt->path);
      const std::string sub = path.empty() ? key : path + "." + key;
      YAML::Node child, key_node;
      bool found = false;
      if (node && node.IsMap())
        for (auto it = node.begin(); it != node.end(); ++it)
          if (it->first.IsScalar() && it->first.Scalar() == key) {
            key_node.reset(it->first);
            child.reset(it->second);
            found = true;
          }
      if (found && !child.IsNull()) {
        const std::string kloc = where(sub, key_node);
        c_.where_[sub] = kloc;
        c_.given_[sub] = true;
        value(*opt, child, sub, kloc);
      } else if (found) {
        fail(where(sub, key_node), sub,
             opt->kind == Kind::Section ? "has no value (give its keys, or leave the section out)" : "has no value");
      } else if (opt->required) {
        fail(loc, sub, fmt::format("missing (required{}: {})",
                                   path.empty() ? "" : " in '" + path + "'", opt->meaning));
      } else if (!opt->default_value.empty()) {
        c_.where_[sub] = loc + " (default)";
        value(*opt, YAML::Load(opt->default_value), sub, loc + " (default)");
      } else if (opt->kind == Kind::Section && opt->implicit) {
        c_.where_[sub] = loc;
        c_.sections_[sub] = true;
        section(YAML::Node(), opt->path, sub, loc);
      }
    }
  }

  void value(const Option& o, const YAML::Node& n, const std::string& path, const std::string& loc) {
    switch (o.kind) {
      case Kind::Section:
        c_.sections_[path] = true;
        section(n, o.path, path, loc);
        return;
      case Kind::List: {
        if (!n.IsSequence()) fail(loc, path, "must be a list of sections ([{...}, ...] or '- ...' items)");
        c_.lists_[path] = n.size();
        for (std::size_t i = 0; i < n.size(); ++i) {
          const std::string item = fmt::format("{}.{}", path, i);
          const std::string iloc = where(item, n[i]);
          c_.where_[item] = iloc;
          c_.sections_[item] = true;
          if (!n[i].IsMap()) fail(iloc, item, "each item must be a section (a map of keys)");
          section(n[i], o.path + "[]", item, iloc);
        }
        return;
      }
      case Kind::Real:
        c_.values_[path] = ranged(o, real(n, path, loc), path, loc);
        return;
      case Kind::Integer: {
        const long long v = integer(n, path, loc);
        ranged(o, static_cast<double>(v), path, loc);
        c_.values_[path] = v;
        return;
      }
      case Kind::Boolean: {
        const std::string s = scalar(n, path, loc, "true or false");
        std::string l;
        for (char ch : s) l += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        if (l != "true" && l != "false") fail(loc, path, fmt::format("must be true or false, got '{}'", s));
        unquoted(n, path, loc, "true or false");
        c_.values_[path] = l == "true";
        return;
      }
      case Kind::Text: {
        const std::string s = scalar(n, path, loc, "text");
        if (s.empty()) fail(loc, path, "must not be empty");
        c_.values_[path] = s;
        return;
      }
      case Kind::Choice:
        c_.values_[path] = chosen(o, n, path, loc);
        return;
      case Kind::Vector: {
        std::vector<double> v = real_list(o, n, path, loc);
        if (static_cast<int>(v.size()) != o.size)
          fail(loc, path, fmt::format("must have {} values, got {}", o.size, v.size()));
        c_.values_[path] = v;
        return;
      }
      case Kind::RealList: {
        std::vector<double> v = real_list(o, n, path, loc);
        if (v.empty()) fail(loc, path, "must not be empty");
        if (o.increasing)
          for (std::size_t i = 1; i < v.size(); ++i)
            if (!(v[i] > v[i - 1]))
              fail(loc, path, fmt::format("must be strictly increasing, but {} follows {}",
                                          fmt_num(v[i]), fmt_num(v[i - 1])));
        c_.values_[path] = v;
        return;
      }
      case Kind::ChoiceList: {
        if (!n.IsSequence()) fail(loc, path, fmt::format("must be a list of: {}", join(o.choices)));
        if (n.size() == 0) fail(loc, path, "must not be empty");
        std::vector<std::string> v;
        for (std::size_t i = 0; i < n.size(); ++i) {
          std::string s = chosen(o, n[i], path, loc);
          if (std::find(v.begin(), v.end(), s) != v.end())
            fail(loc, path, fmt::format("'{}' is listed twice", s));
          v.push_back(std::move(s));
        }
        c_.values_[path] = v;
        return;
      }
      case Kind::RealOrChoice: {
        const std::string s = scalar(n, path, loc, "a number or one of: " + join(o.choices));
        if (std::find(o.choices.begin(), o.choices.end(), s) != o.choices.end()) {
          c_.values_[path] = s;
          return;
        }
        double x = 0;
        if (!parse_real(s, x))
          fail(loc, path, fmt::format("must be a number or one of: {}; got '{}'", join(o.choices), s));
        unquoted(n, path, loc, "a number or one of: " + join(o.choices));
        if (!std::isfinite(x)) fail(loc, path, fmt::format("must be a finite number, got '{}'", s));
        c_.values_[path] = ranged(o, x, path, loc);
        return;
      }
      case Kind::RealOrTable:
        if (n.IsScalar()) {
          c_.values_[path] = ranged(o, real(n, path, loc), path, loc);
          return;
        }
        c_.values_[path] = table(o, n, path, loc);
        return;
      case Kind::Table:
        c_.values_[path] = table(o, n, path, loc);
        return;
    }
  }

  [[noreturn]] void fail(const std::string& loc, const std::string& path, const std::string& msg) {
    throw InputError(fmt::format("{}: key '{}': {}", loc, path, msg));
  }

  std::string where(const std::string& path, const YAML::Node& n) const {
    // a value that came from --set is located by the --set that gave it
    for (const auto& [p, text] : overrides)
      if (path == p || (path.size() > p.size() && path.compare(0, p.size(), p) == 0 &&
                        path[p.size()] == '.'))
        return text;
    if (n && n.Mark().line >= 0) return fmt::format("{}:{}", origin_, n.Mark().line + 1);
    return origin_;
  }

  static bool parse_real(const std::string& s, double& out) {
    // decimal only: strtod also reads hexadecimal (0x10 as 16), which whole numbers do not take
    if (s.empty() || s.find_first_of("xX") != std::string::npos) return false;
    errno = 0;
    char* end = nullptr;
    out = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && errno != ERANGE;
  }

private:
  std::string scalar(const YAML::Node& n, const std::string& path, const std::string& loc,
                     const std::string& expected) {
    if (!n.IsScalar()) fail(loc, path, fmt::format("must be {}, got a {}", expected,
                                                   n.IsMap() ? "section" : "list"));
    return n.Scalar();
  }

  // A quoted scalar ("301", '0.5', !!str 5) is text in YAML, not a number or a truth value: a
  // value the file quotes is rejected rather than read as what it looks like.
  static bool quoted(const YAML::Node& n) {
    return n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str";
  }

  void unquoted(const YAML::Node& n, const std::string& path, const std::string& loc,
                const std::string& expected) {
    if (quoted(n))
      fail(loc, path, fmt::format("must be {}, got the quoted text '{}' (write it without quotes)", expected,
                                  n.Scalar()));
  }

  double real(const YAML::Node& n, const std::string& path, const std::string& loc) {
    const std::string s = scalar(n, path, loc, "a number");
    double x = 0;
    if (!parse_real(s, x)) fail(loc, path, fmt::format("must be a number, got '{}'", s));
    unquoted(n, path, loc, "a number");
    if (!std::isfinite(x)) fail(loc, path, fmt::format("must be a finite number, got '{}'", s));
    return x;
  }

  long long integer(const YAML::Node& n, const std::string& path, const std::string& loc) {
    const std::string s = scalar(n, path, loc, "a whole number");
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || end != s.c_str() + s.size())
      fail(loc, path, fmt::format("must be a whole number, got '{}'", s));
    if (errno == ERANGE)
      fail(loc, path, fmt::format("must be a whole number, got '{}', which is out of range (beyond ±{})", s,
                                  std::numeric_limits<long long>::max()));
    unquoted(n, path, loc, "a whole number");
    return v;
  }

  double ranged(const Option& o, double x, const std::string& path, const std::string& loc) {
    const bool low = o.min && (o.min_inclusive ? x < *o.min : x <= *o.min);
    const bool high = o.max && (o.max_inclusive ? x > *o.max : x >= *o.max);
    if (low || high)
      fail(loc, path, fmt::format("must be {}{}, got {}", describe_numeric(o),
                                  o.unit.empty() || o.unit == "-" ? "" : " " + o.unit, fmt_num(x)));
    return x;
  }

  static std::string describe_numeric(const Option& o) {
    Option copy = o;
    copy.choices.clear();
    copy.columns.clear();
    copy.increasing = false;
    if (copy.kind == Kind::Vector) copy.kind = Kind::Real;
    return describe_range(copy);
  }

  std::string chosen(const Option& o, const YAML::Node& n, const std::string& path,
                     const std::string& loc) {
    const std::string s = scalar(n, path, loc, "one of: " + join(o.choices));
    if (std::find(o.choices.begin(), o.choices.end(), s) == o.choices.end())
      fail(loc, path, fmt::format("'{}' is not allowed; {}", s, did_you_mean(s, o.choices)));
    return s;
  }

  std::vector<double> real_list(const Option& o, const YAML::Node& n, const std::string& path,
                                const std::string& loc) {
    if (!n.IsSequence()) fail(loc, path, "must be a list of numbers [a, b, ...]");
    std::vector<double> v;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string item = fmt::format("{}[{}]", path, i);
      v.push_back(ranged(o, real(n[i], item, where(path, n[i])), item, where(path, n[i])));
    }
    return v;
  }

  std::vector<Row> table(const Option& o, const YAML::Node& n, const std::string& path,
                         const std::string& loc) {
    const std::size_t cols = o.columns.size();
    const std::string shape = fmt::format("a table of rows [{}]", join(o.columns));
    if (!n.IsSequence()) fail(loc, path, "must be " + (o.kind == Kind::RealOrTable ? "a number or " : std::string()) + shape);
    if (n.size() < 2) fail(loc, path, fmt::format("must be {} with at least 2 rows", shape));
    std::vector<Row> rows;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string rloc = where(path, n[i]);
      const std::string item = fmt::format("{}[{}]", path, i);
      if (!n[i].IsSequence() || n[i].size() != cols)
        fail(rloc, item, fmt::format("each row must be [{}]", join(o.columns)));
      Row r;
      for (std::size_t j = 0; j < cols; ++j) {
        const double x = real(n[i][j], item, rloc);
        if (j == 0) {
          if (x < 0.0 || x > 1.0)
            fail(rloc, item, fmt::format("the first column ({}) must be in 0 .. 1, got {}", o.columns[0], fmt_num(x)));
          if (!rows.empty() && !(x > rows.back()[0]))
            fail(rloc, item, fmt::format("the first column must be strictly increasing, but {} follows {}",
                                         fmt_num(x), fmt_num(rows.back()[0])));
        } else {
          ranged(o, x, item, rloc);
        }
        r.push_back(x);
      }
      rows.push_back(std::move(r));
    }
    return rows;
  }

  Case& c_;
  std::string origin_;
};

namespace {

std::string read_file(const std::string& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw InputError(fmt::format("{}: is a folder, not a case file", file));
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the case file", file));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Text files only: no NUL bytes, valid UTF-8.
void check_text(const std::string& text, const std::string& origin) {
  int line = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    std::size_t len = 1;
    if (c == '\n') ++line;
    if (c == 0 || (c < 0x20 && c != '\n' && c != '\r' && c != '\t'))
      throw InputError(fmt::format("{}:{}: not a text file (control byte 0x{:02x})", origin, line, c));
    if (c >= 0x80) {
      len = (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
      bool ok = len != 0 && i + len <= text.size();
      for (std::size_t k = 1; ok && k < len; ++k)
        ok = (static_cast<unsigned char>(text[i + k]) >> 6) == 0x2;
      if (!ok)
        throw InputError(fmt::format("{}:{}: not a text file (invalid UTF-8 byte 0x{:02x})", origin, line, c));
    }
    i += len;
  }
}

// Applies one "a.b.0.c=value" to the document.
void apply_override(YAML::Node& root, const std::string& spec, std::map<std::string, std::string>& origins) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("--set {}: expected key.path=value", spec));
  const std::string path = spec.substr(0, eq);
  const std::string text = spec.substr(eq + 1);
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("--set {}: key '{}': the value is not valid YAML ({})", spec, path, e.msg));
  }
  if (!value || value.IsNull())
    throw InputError(fmt::format("--set {}: key '{}': has no value", spec, path));
  if (path.find_first_of(" \t") != std::string::npos)
    throw InputError(fmt::format("--set {}: key '{}': a key has no spaces", spec, path));
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw InputError(fmt::format("--set {}: key '{}': empty key component", spec, path));
    parts.push_back(p);
  }
  if (!path.empty() && path.back() == '.')  // getline drops the empty last component
    throw InputError(fmt::format("--set {}: key '{}': empty key component", spec, path));
  // descend without rebinding yaml-cpp handles by assignment (which would overwrite)
  std::vector<YAML::Node> chain{root};
  std::string sofar;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node cur = chain.back();
    const std::string& p = parts[i];
    sofar += (sofar.empty() ? "" : ".") + p;
    YAML::Node next;
    if (cur.IsSequence()) {
      char* end = nullptr;
      const long idx = std::strtol(p.c_str(), &end, 10);
      if (*end != '\0' || idx < 0 || static_cast<std::size_t>(idx) >= cur.size())
        throw InputError(fmt::format("--set {}: key '{}': '{}' has {} items; '{}' is not an index of it",
                                     spec, path, sofar.substr(0, sofar.rfind('.')), cur.size(), p));
      next.reset(cur[static_cast<std::size_t>(idx)]);
    } else {
      if (!cur.IsMap() && !cur.IsNull())
        throw InputError(fmt::format("--set {}: key '{}': '{}' is not a section", spec, path, sofar));
      if (!cur[p] || cur[p].IsNull()) {
        // a missing list cannot be indexed: say so rather than let the list become a section
        const std::string& nxt = parts[i + 1];
        if (!nxt.empty() && nxt.find_first_not_of("0123456789") == std::string::npos)
          throw InputError(fmt::format("--set {}: key '{}': the case has no '{}', so it has no item {}", spec, path,
                                       sofar, nxt));
        cur[p] = YAML::Node(YAML::NodeType::Map);
      }
      next.reset(cur[p]);
    }
    chain.push_back(next);
  }
  YAML::Node last = chain.back();
  const std::string& key = parts.back();
  if (last.IsSequence()) {
    char* end = nullptr;
    const long idx = std::strtol(key.c_str(), &end, 10);
    if (*end != '\0' || idx < 0 || static_cast<std::size_t>(idx) >= last.size())
      throw InputError(fmt::format("--set {}: key '{}': '{}' is not an index of the list", spec, path, key));
    last[static_cast<std::size_t>(idx)] = value;
  } else if (last.IsMap() || last.IsNull()) {
    last[key] = value;
  } else {
    throw InputError(fmt::format("--set {}: key '{}': its parent is not a section", spec, path));
  }
  origins[path] = "--set " + spec;
  // time.duration and time.steps exclude each other: setting one on the command line replaces
  // the other given in the file
  if ((path == "time.steps" || path == "time.duration") && root["time"] && root["time"].IsMap()) {
    const std::string other = path == "time.steps" ? "duration" : "steps";
    if (!origins.count("time." + other)) root["time"].remove(other);
  }
}

// Rules that involve more than one key.
void cross_checks(const Case& c) {
  if (c.has("time.duration") == c.has("time.steps"))
    c.fail("time", "give exactly one of 'time.duration' and 'time.steps'");
  if (c.has("time.duration")) {
    // a whole number of steps, to a thousandth of a step (a time.dt of 1/60 s written 0.0166667
    // gives 59.99988 steps in 1 s), so that the run ends where the case says
    const double T = c.real("time.duration"), dt = c.real("time.dt"), n = T / dt;
    const double whole = std::round(n);
    if (std::isfinite(n) && whole >= 1.0 && std::fabs(n - whole) > 1e-3)
      c.fail("time.duration",
             n < 1.0 ? fmt::format("{} s is {:.6g} of a step of time.dt = {} s: give {:.10g} s, or time.steps", T, n,
                                   dt, dt)
                     : fmt::format("{} s is {:.6g} steps of time.dt = {} s, not a whole number: give {:.10g} or "
                                   "{:.10g} s, or time.steps", T, n, dt, std::floor(n) * dt, std::ceil(n) * dt));
  }

  const bool wing = c.has("wing");
  const std::size_t nprop = c.count("propellers");
  if (!wing && nprop == 0) c.fail("case", "the case has neither a wing nor propellers");

  if (wing) {
    const std::size_t nsec = c.count("wing.sections");
    if (nsec > 0) {
      for (const char* k : {"wing.chord", "wing.twist", "wing.sweep", "wing.planform", "wing.x_le"})
        if (c.given(k))
          c.fail(k, "not allowed together with 'wing.sections' (give chord, twist and x_le per section)");
      if (nsec < 2) c.fail("wing.sections", "needs at least 2 sections (root and tip)");
      const double b = c.real("wing.semi_span");
      double prev = -1.0;
      for (std::size_t i = 0; i < nsec; ++i) {
        const std::string p = fmt::format("wing.sections.{}.y", i);
        const double y = c.real(p);
        if (!(y > prev)) c.fail(p, fmt::format("section stations must be strictly increasing, but {} follows {}", y, prev));
        prev = y;
      }
      if (std::fabs(c.real("wing.sections.0.y")) > 1e-9 * b)
        c.fail("wing.sections.0.y", "the first section must be the root, y = 0");
      const std::string tip = fmt::format("wing.sections.{}.y", nsec - 1);
      if (std::fabs(c.real(tip) - b) > 1e-9 * b)
        c.fail(tip, fmt::format("the last section must be the tip, y = semi_span = {} m", b));
    } else if (!c.has("wing.chord")) {
      c.fail("wing", "missing key 'wing.chord' (required unless 'wing.sections' is given)");
    }
    try {
      aero::Airfoil::parse(c.text("wing.airfoil"));
    } catch (const std::invalid_argument& e) {
      c.fail("wing.airfoil", e.what());
    }
    if (c.has("wing.motion") && c.has("wing.structure"))
      c.fail("wing.motion", "prescribed motion is for a rigid wing; remove it or 'wing.structure'");
  }

  const std::string trim = c.text("trim.condition");
  for (std::size_t i = 0; i < nprop; ++i) {
    const std::string p = fmt::format("propellers.{}", i);
    if (wing) {
      if (c.has(p + ".hub")) c.fail(p + ".hub", "a propeller on a wing is placed by span_fraction, not hub");
      if (!c.has(p + ".span_fraction")) c.fail(p, fmt::format("missing key '{}.span_fraction' (the pylon station on the wing)", p));
    } else {
      if (!c.has(p + ".hub")) c.fail(p, fmt::format("missing key '{}.hub' (an isolated propeller needs its hub position)", p));
      if (c.has(p + ".span_fraction")) c.fail(p + ".span_fraction", "there is no wing; place the propeller with hub");
    }
    if (!(c.real(p + ".hub_radius") < c.real(p + ".radius")))
      c.fail(p + ".hub_radius", fmt::format("must be less than radius = {} m, got {} m",
                                             c.real(p + ".radius"), c.real(p + ".hub_radius")));
    if (trim == "none" && !c.has(p + ".collective"))
      c.fail(p, fmt::format("missing key '{}.collective' (required unless trim.condition sets it)", p));
    try {
      aero::Airfoil::parse(c.text(p + ".airfoil"));
    } catch (const std::invalid_argument& e) {
      c.fail(p + ".airfoil", e.what());
    }
  }

  if (trim == "thrusting" && !c.has("trim.thrust"))
    c.fail("trim", "missing key 'trim.thrust' (required with condition: thrusting)");
  if (trim != "thrusting" && c.has("trim.thrust"))
    c.fail("trim.thrust", "only used with condition: thrusting");
  if (trim != "none" && nprop == 0) c.fail("trim.condition", "there is no propeller to trim");
  if (c.text("interaction") != "none" && nprop == 0)
    c.fail("interaction", "propeller interaction needs at least one propeller");
  if (c.given("interaction_paths") && c.text("interaction") != "fully_coupled")
    c.fail("interaction_paths", "only used with interaction: fully_coupled");
  if (c.given("interaction_paths") && !wing)
    c.fail("interaction_paths", "needs a wing (an isolated propeller has nothing to interact with)");

  // propellers side by side on a wing: their discs may not overlap, nor a disc its mirror image
  if (wing) {
    const double b = c.real("wing.semi_span");
    const bool mirrored = c.text("wing.root") == "symmetry";
    for (std::size_t i = 0; i < nprop; ++i) {
      const std::string p = fmt::format("propellers.{}", i);
      const double yi = c.real(p + ".span_fraction") * b, ri = c.real(p + ".radius");
      if (mirrored && yi < ri)
        c.fail(p + ".span_fraction", fmt::format("the disc (radius {} m at y = {} m) crosses the symmetry plane "
                                                 "y = 0 and overlaps its mirror image (wing.root: symmetry)", ri, yi));
      for (std::size_t j = 0; j < i; ++j) {
        const std::string q = fmt::format("propellers.{}", j);
        const double yj = c.real(q + ".span_fraction") * b, rj = c.real(q + ".radius");
        if (std::fabs(yi - yj) < ri + rj)
          c.fail(p + ".span_fraction", fmt::format("its disc (y = {} m, radius {} m) overlaps the disc of {} "
                                                   "(y = {} m, radius {} m)", yi, ri, q, yj, rj));
      }
    }
  }

  // the simulated time, for the checks of times inside the run
  const double t_end = c.has("time.steps") ? c.real("time.dt") * double(c.integer("time.steps")) : c.real("time.duration");
  if (c.has("excitation")) {
    const bool at_hub = c.is_choice("excitation.station", "hub");
    if (wing && at_hub)
      c.fail("excitation.station", "hub is for an isolated propeller on its pylon; on a wing give a station y or tip");
    if (wing && !c.has("wing.structure"))
      c.fail("excitation", "an impulse needs a flexible wing ('wing.structure')");
    if (!wing && !at_hub)
      c.fail("excitation.station", "an isolated propeller is excited at its hub: station: hub");
    if (!wing && nprop != 1)
      c.fail("excitation", fmt::format("an impulse at the hub takes exactly one propeller, not {}", nprop));
    if (!wing && !c.has("propellers.0.pylon"))
      c.fail("excitation", "an impulse at the hub needs the pylon's hinges ('propellers.0.pylon')");
    if (!wing && c.text("interaction") == "none")
      c.fail("interaction", "a propeller on its pylon needs a propeller model: hybrid (blade elements) or "
                            "fully_coupled (lifting lines)");
    if (!(c.real("excitation.start") < t_end))
      c.fail("excitation.start", fmt::format("the impulse would begin at {} s, after the run ends at {} s",
                                             c.real("excitation.start"), t_end));
    if (wing && !c.is_choice("excitation.station", "tip") && c.real("excitation.station") > c.real("wing.semi_span"))
      c.fail("excitation.station", fmt::format("y = {} m is off the wing (semi_span = {} m)",
                                               c.real("excitation.station"), c.real("wing.semi_span")));
  }
  if (c.has("sweep.band") && !(c.reals("sweep.band")[0] < c.reals("sweep.band")[1]))
    c.fail("sweep.band", "needs fmin < fmax");
  if (c.has("sweep")) {
    for (const auto& m : c.texts("sweep.monitor")) {
      if ((m == "pylon_pitch" || m == "pylon_yaw") && nprop == 0)
        c.fail("sweep.monitor", fmt::format("'{}' needs a propeller", m));
      if ((m == "tip_heave" || m == "tip_pitch") && !wing)
        c.fail("sweep.monitor", fmt::format("'{}' needs a wing (an isolated propeller: monitor [pylon_pitch, pylon_yaw])", m));
    }
  }
  {
    namespace fs = std::filesystem;
    const fs::path dir = c.text("output.dir");
    if (dir.empty()) c.fail("output.dir", "has no value");
    std::error_code ec;
    fs::path probe = fs::absolute(dir, ec);
    while (!ec && !fs::exists(probe, ec) && probe.has_parent_path() && probe != probe.parent_path())
      probe = probe.parent_path();
    if (!ec && fs::exists(probe, ec) && !fs::is_directory(probe, ec))
      c.fail("output.dir", fmt::format("'{}' cannot be a folder: {} is a file", dir.string(), probe.string()));
    if (!ec && fs::is_directory(probe, ec) && ::access(probe.c_str(), W_OK | X_OK) != 0)
      c.fail("output.dir", fmt::format("'{}' cannot be written: no write permission in {}", dir.string(), probe.string()));
  }
  const std::string& name = c.text("case");
  for (char ch : name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.'))
      c.fail("case", fmt::format("'{}' must be letters, digits, '_', '-' or '.' (it names a folder)", name));
}

}  // namespace

Case Case::parse(const std::string& text, const std::string& origin,
                 const std::vector<std::string>& overrides) {
  check_text(text, origin);
  YAML::Node root;
  try {
    const std::vector<YAML::Node> docs = YAML::LoadAll(text);
    for (std::size_t k = 1; k < docs.size(); ++k)  // an empty document after a closing '---' is harmless
      if (docs[k] && !docs[k].IsNull())
        throw InputError(fmt::format("{}:{}: a second YAML document ('---'); a case file holds one", origin,
                                     docs[k].Mark().line + 1));
    if (!docs.empty()) root = docs.front();
  } catch (const YAML::ParserException& e) {
    throw InputError(fmt::format("{}:{}: YAML syntax error: {}", origin, e.mark.line + 1, e.msg));
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: YAML error: {}", origin, e.msg));
  }
  if (!root || root.IsNull()) throw InputError(fmt::format("{}: the case file is empty", origin));
  if (!root.IsMap())
    throw InputError(fmt::format("{}:{}: the case file must be a map of keys (flow:, time:, ...)",
                                 origin, root.Mark().line + 1));
  Case c;
  c.file_ = origin;
  Resolver r(c, origin);
  for (const auto& spec : overrides) apply_override(root, spec, r.overrides);
  // the case name defaults to the file name
  if (!root["case"]) {
    std::string stem = std::filesystem::path(origin).stem().string();
    if (stem.empty()) stem = "case";
    root["case"] = stem;
    r.overrides["case"] = origin + " (name from the file name)";
  }
  r.section(root, "", "", origin + ":1");
  if (!c.has("output.dir")) {
    c.values_["output.dir"] = "out/" + c.text("case");
    c.where_["output.dir"] = origin + " (default)";
  }
  cross_checks(c);
  return c;
}

Case Case::load(const std::string& file, const std::vector<std::string>& overrides) {
  return parse(read_file(file), file, overrides);
}

bool Case::given(std::string_view path) const { return given_.count(path) > 0; }

bool Case::has(std::string_view path) const {
  return values_.count(path) || sections_.count(path) || lists_.count(path);
}

std::size_t Case::count(std::string_view path) const {
  const auto it = lists_.find(path);
  return it == lists_.end() ? 0 : it->second;
}

const Value& Case::value(std::string_view path) const {
  const auto it = values_.find(path);
  if (it == values_.end())
    throw std::logic_error(fmt::format("internal: case value '{}' read but not present", path));
  return it->second;
}

double Case::real(std::string_view path) const {
  const Value& v = value(path);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i);
  throw std::logic_error(fmt::format("internal: case value '{}' is not a real", path));
}

double Case::radians(std::string_view path) const { return real(path) * std::numbers::pi / 180.0; }

long long Case::integer(std::string_view path) const {
  const auto* i = std::get_if<long long>(&value(path));
  if (!i) throw std::logic_error(fmt::format("internal: case value '{}' is not an integer", path));
  return *i;
}

bool Case::boolean(std::string_view path) const {
  const auto* b = std::get_if<bool>(&value(path));
  if (!b) throw std::logic_error(fmt::format("internal: case value '{}' is not a boolean", path));
  return *b;
}

const std::string& Case::text(std::string_view path) const {
  const auto* s = std::get_if<std::string>(&value(path));
  if (!s) throw std::logic_error(fmt::format("internal: case value '{}' is not text", path));
  return *s;
}

const std::vector<double>& Case::reals(std::string_view path) const {
  const auto* v = std::get_if<std::vector<double>>(&value(path));
  if (!v) throw std::logic_error(fmt::format("internal: case value '{}' is not a list of reals", path));
  return *v;
}

const std::vector<std::string>& Case::texts(std::string_view path) const {
  const auto* v = std::get_if<std::vector<std::string>>(&value(path));
  if (!v) throw std::logic_error(fmt::format("internal: case value '{}' is not a list of choices", path));
  return *v;
}

std::vector<Row> Case::table(std::string_view path) const {
  const Value& v = value(path);
  if (const auto* t = std::get_if<std::vector<Row>>(&v)) return *t;
  if (const auto* d = std::get_if<double>(&v)) return {{0.0, *d}, {1.0, *d}};
  throw std::logic_error(fmt::format("internal: case value '{}' is not a table", path));
}

bool Case::is_choice(std::string_view path, std::string_view choice) const {
  const auto* s = std::get_if<std::string>(&value(path));
  return s && *s == choice;
}

std::string Case::where(std::string_view path) const {
  std::string p(path);
  while (true) {
    const auto it = where_.find(p);
    if (it != where_.end()) return it->second;
    const auto dot = p.rfind('.');
    if (dot == std::string::npos) return file_;
    p = p.substr(0, dot);
  }
}

void Case::fail(std::string_view path, const std::string& message) const {
  throw InputError(fmt::format("{}: key '{}': {}", where(path), path, message));
}

nlohmann::json Case::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  auto pointer = [](const std::string& path) {
    std::string p = "/" + path;
    std::replace(p.begin(), p.end(), '.', '/');
    return nlohmann::json::json_pointer(p);
  };
  for (const auto& [path, count] : lists_)
    if (count == 0) j[pointer(path)] = nlohmann::json::array();
  for (const auto& [path, v] : values_) {
    std::visit([&](const auto& x) { j[pointer(path)] = x; }, v);
  }
  return j;
}

}  // namespace swirl::caseio
