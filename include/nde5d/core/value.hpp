#pragma once
// The tree every option passes through: what a job file, a `--set` flag,
// capture.yaml or a robot YAML spells, and what report.json's `options`
// echo back. Schemas (nde5d/core/schema.hpp) decode it into Options structs
// and encode those back into it, so YAML and JSON meet only at its edges.

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace nde5d {

class Value {
 public:
  enum class Type { null, scalar, list, map };
  /// How an encoded scalar is written as JSON. Everything read from YAML is
  /// `text`: the schema, not the YAML tag, decides what a scalar means.
  enum class Scalar { text, number, boolean };

  Value() = default;  ///< null
  static Value text(std::string text);
  /// Shortest text that reads back as exactly `v` (non-finite values are a bug).
  static Value number(double v);
  static Value integer(long long v);
  static Value boolean(bool b);
  static Value list(std::vector<Value> items = {});
  static Value map();

  [[nodiscard]] Type type() const { return type_; }
  [[nodiscard]] bool is_null() const { return type_ == Type::null; }
  [[nodiscard]] bool is_scalar() const { return type_ == Type::scalar; }
  [[nodiscard]] bool is_list() const { return type_ == Type::list; }
  [[nodiscard]] bool is_map() const { return type_ == Type::map; }

  /// A scalar's text as written; empty for other types.
  [[nodiscard]] const std::string& scalar() const { return text_; }
  [[nodiscard]] Scalar scalar_kind() const { return scalar_kind_; }

  /// A list's items (empty for other types).
  [[nodiscard]] const std::vector<Value>& items() const { return items_; }
  std::vector<Value>& items() { return items_; }
  void push_back(Value v);

  /// A map's entries in the order they were written.
  [[nodiscard]] const std::vector<std::pair<std::string, Value>>& entries() const {
    return entries_;
  }
  [[nodiscard]] const Value* find(std::string_view key) const;
  Value* find(std::string_view key);
  [[nodiscard]] bool has(std::string_view key) const { return find(key) != nullptr; }
  /// Replaces the entry `key` or appends it; turns a null into a map.
  Value& set(const std::string& key, Value v);
  void erase(std::string_view key);

  /// Items of a list, entries of a map, 0 otherwise.
  [[nodiscard]] size_t size() const;
  /// 1-based line in the file it was read from; 0 when made in code.
  [[nodiscard]] int line() const { return line_; }
  void set_line(int line) { line_ = line; }

  friend bool operator==(const Value& a, const Value& b);

 private:
  Type type_ = Type::null;
  Scalar scalar_kind_ = Scalar::text;
  std::string text_;
  std::vector<Value> items_;
  std::vector<std::pair<std::string, Value>> entries_;
  int line_ = 0;
};

/// Parses YAML (JSON is YAML too). Throws FileError(source, "line N: ...")
/// for malformed text, a key given twice, nesting deeper than 64, or aliases
/// that expand it to more than 4 values a byte of text (at least 65536).
Value parse_yaml(std::string_view text, const std::string& source);

/// Reads and parses a YAML file; FileError naming it when it is missing,
/// unreadable or malformed.
Value read_yaml_file(const std::filesystem::path& path);

/// One-line flow text ("[0.3, 0.2]", "{xyz: [0, 0, 1]}"), for docs and messages.
std::string to_flow_text(const Value& v);

}  // namespace nde5d
