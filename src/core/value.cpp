#include "nde5d/core/value.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "nde5d/core/error.hpp"

namespace nde5d {

Value Value::text(std::string text) {
  Value v;
  v.type_ = Type::scalar;
  v.text_ = std::move(text);
  return v;
}

Value Value::number(double x) {
  NDE5D_ASSERT(std::isfinite(x));
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);  // shortest round trip
  NDE5D_ASSERT(ec == std::errc());
  Value v = text(std::string(buf, end));
  v.scalar_kind_ = Scalar::number;
  return v;
}

Value Value::integer(long long x) {
  Value v = text(std::to_string(x));
  v.scalar_kind_ = Scalar::number;
  return v;
}

Value Value::boolean(bool b) {
  Value v = text(b ? "true" : "false");
  v.scalar_kind_ = Scalar::boolean;
  return v;
}

Value Value::list(std::vector<Value> items) {
  Value v;
  v.type_ = Type::list;
  v.items_ = std::move(items);
  return v;
}

Value Value::map() {
  Value v;
  v.type_ = Type::map;
  return v;
}

void Value::push_back(Value v) {
  if (type_ == Type::null) type_ = Type::list;
  NDE5D_ASSERT(type_ == Type::list);
  items_.push_back(std::move(v));
}

const Value* Value::find(std::string_view key) const {
  for (const auto& [k, v] : entries_)
    if (k == key) return &v;
  return nullptr;
}

Value* Value::find(std::string_view key) {
  for (auto& [k, v] : entries_)
    if (k == key) return &v;
  return nullptr;
}

Value& Value::set(const std::string& key, Value v) {
  if (type_ == Type::null) type_ = Type::map;
  NDE5D_ASSERT(type_ == Type::map);
  if (Value* old = find(key)) return *old = std::move(v);
  entries_.emplace_back(key, std::move(v));
  return entries_.back().second;
}

void Value::erase(std::string_view key) {
  std::erase_if(entries_, [&](const auto& kv) { return kv.first == key; });
}

size_t Value::size() const {
  return type_ == Type::list ? items_.size() : type_ == Type::map ? entries_.size() : 0;
}

bool operator==(const Value& a, const Value& b) {
  return a.type_ == b.type_ && a.text_ == b.text_ && a.items_ == b.items_ &&
         a.entries_ == b.entries_;
}

namespace {

constexpr int kMaxDepth = 64;

// How many values a text may expand to: aliases (`*a`) repeat a node without
// repeating its text, so `&a [1, 1]`, `&b [*a, *a]`, ... doubles the tree at
// every line. Without aliases a value takes at least a byte of text.
size_t max_values(std::string_view text) { return std::max<size_t>(1 << 16, 4 * text.size()); }

Value from_yaml(const YAML::Node& node, const std::string& source, int depth, size_t& values_left) {
  const int line = node.Mark().line + 1;
  const auto fail = [&](const std::string& what) {
    throw FileError(source, "line " + std::to_string(line) + ": " + what);
  };
  if (depth > kMaxDepth) fail("nested deeper than " + std::to_string(kMaxDepth) + " levels");
  if (values_left == 0) fail("aliases expand the document to too many values");
  --values_left;
  Value out;
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      out = Value::text(node.Scalar());
      break;
    case YAML::NodeType::Sequence:
      out = Value::list();
      for (const YAML::Node& item : node)
        out.push_back(from_yaml(item, source, depth + 1, values_left));
      break;
    case YAML::NodeType::Map:
      out = Value::map();
      for (const auto& kv : node) {
        if (!kv.first.IsScalar()) fail("a key must be a plain name");
        const std::string key = kv.first.Scalar();
        if (out.has(key)) fail("'" + key + "' is given twice");
        out.set(key, from_yaml(kv.second, source, depth + 1, values_left));
      }
      break;
    default:  // Null, Undefined
      break;
  }
  out.set_line(line);
  return out;
}

}  // namespace

Value parse_yaml(std::string_view text, const std::string& source) {
  try {
    size_t values_left = max_values(text);
    return from_yaml(YAML::Load(std::string(text)), source, 0, values_left);
  } catch (const YAML::ParserException& e) {
    throw FileError(source, "line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw FileError(source, e.what());
  }
}

Value read_yaml_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw FileError(path.string(), "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string(), "cannot open for reading");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_yaml(text.str(), path.string());
}

std::string to_flow_text(const Value& v) {
  switch (v.type()) {
    case Value::Type::null:
      return "~";
    case Value::Type::scalar:
      return v.scalar();
    case Value::Type::list: {
      std::string s = "[";
      for (size_t i = 0; i < v.items().size(); ++i)
        s += (i ? ", " : "") + to_flow_text(v.items()[i]);
      return s + "]";
    }
    case Value::Type::map: {
      std::string s = "{";
      for (size_t i = 0; i < v.entries().size(); ++i)
        s += (i ? ", " : "") + v.entries()[i].first + ": " + to_flow_text(v.entries()[i].second);
      return s + "}";
    }
  }
  return "";
}

}  // namespace nde5d
