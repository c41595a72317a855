#pragma once
// The case-file schema: every option declared once, with type, unit, default, allowed values
// and meaning. Validation (case.hpp), `swirl schema` and the README's key reference are all
// generated from this one table (options() in schema.cpp).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace swirl::caseio {

enum class Kind {
  Section,      ///< a map of further options
  List,         ///< a list of sections (schema path "name[]" declares the item)
  Real,         ///< a finite number
  Integer,      ///< a whole number
  Boolean,      ///< true / false
  Text,         ///< free text
  Choice,       ///< one of `choices`
  Vector,       ///< a fixed number (`size`) of reals
  Table,        ///< rows [x, v1, ...]; x a fraction in [0, 1], strictly increasing
  RealOrTable,  ///< a constant, or a two-column table [x, v] as above
  RealList,     ///< a list of reals (strictly increasing when `increasing`)
  ChoiceList,   ///< a list of `choices`
  RealOrChoice  ///< a real, or one of `choices`
};

/// One declared option. `path` is dotted; list items are written "propellers[].radius".
struct Option {
  std::string path;
  Kind kind = Kind::Real;
  std::string unit;               ///< SI unit ("deg" for angles, "-" for ratios, "" for text)
  std::string default_value;      ///< YAML text of the default; empty when there is none
  std::string default_doc;        ///< how a computed default is obtained (documentation)
  bool required = false;          ///< must be given whenever its parent section is present
  bool implicit = false;          ///< Section: filled with its defaults when absent
  std::optional<double> min, max; ///< range of reals / integers (table value columns)
  bool min_inclusive = true, max_inclusive = true;
  std::vector<std::string> choices;
  std::vector<std::string> columns;  ///< Table / RealOrTable column headings with units
  int size = 0;                       ///< Vector length
  bool increasing = false;            ///< RealList strictly increasing
  std::string meaning;
};

/// The whole declaration, parents before their children.
const std::vector<Option>& options();

/// The option at a schema path ("wing.chord", "propellers[].radius"), or nullptr.
const Option* find_option(std::string_view schema_path);

/// The options directly inside a section or list item (schema path of the parent; "" = top).
std::vector<const Option*> children_of(std::string_view schema_path);

/// "real", "integer", ... as printed by `swirl schema`.
std::string kind_name(Kind kind);

/// Human-readable allowed range / values, e.g. "> 0", "0 .. 1", "one of: a, b".
std::string describe_range(const Option& option);

/// The schema as text (`swirl schema`) or as a Markdown table (README key reference).
std::string schema_text();
std::string schema_markdown();

}  // namespace swirl::caseio
