// The option tree and its YAML edge.

#include "nde5d/core/value.hpp"

#include <gtest/gtest.h>

#include "nde5d/core/error.hpp"

namespace {

using nde5d::FileError;
using nde5d::parse_yaml;
using nde5d::Value;

TEST(Value, YamlBecomesATreeInWrittenOrderWithLines) {
  const Value v = parse_yaml("b: 1\na: [5 mm, {x: true}]\nc:\n", "job.yaml");
  ASSERT_TRUE(v.is_map());
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v.entries()[0].first, "b");
  EXPECT_EQ(v.entries()[1].first, "a");
  const Value& a = *v.find("a");
  ASSERT_TRUE(a.is_list());
  EXPECT_EQ(a.items()[0].scalar(), "5 mm");
  EXPECT_EQ(a.items()[1].find("x")->scalar(), "true");
  EXPECT_TRUE(v.find("c")->is_null());
  EXPECT_EQ(a.line(), 2);
  EXPECT_EQ(to_flow_text(v), "{b: 1, a: [5 mm, {x: true}], c: ~}");
}

TEST(Value, MalformedTextNamesSourceAndLine) {
  try {
    (void)parse_yaml("a: 1\nb: [1, 2\n", "job.yaml");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("job.yaml: line"), std::string::npos) << e.what();
  }
}

// Nine lines of anchors stand for 9^9 values ("billion laughs", found by
// fuzzing: fuzz/regressions/yaml_tree): refused, not copied.
TEST(Value, AliasesThatExpandWithoutBoundAreRefused) {
  std::string text = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (char c = 'b'; c <= 'i'; ++c) {
    const char prev = static_cast<char>(c - 1);
    text += std::string(1, c) + ": &" + c + " [";
    for (int k = 0; k < 9; ++k) text += std::string(k ? ", " : "") + "*" + prev;
    text += "]\n";
  }
  try {
    parse_yaml(text, "job.yaml");
    FAIL() << "accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("job.yaml: line"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("aliases expand the document to too many values"),
              std::string::npos)
        << e.what();
  }
  // A few aliases, as job files use them, are fine.
  EXPECT_NO_THROW(parse_yaml("a: &p [0, 0, 1]\nb: *p\nc: *p\n", "job.yaml"));
}

TEST(Value, AKeyGivenTwiceIsRefused) {
  EXPECT_THROW((void)parse_yaml("a: 1\nb: 2\na: 3\n", "job.yaml"), FileError);
}

TEST(Value, DeepNestingIsRefusedNotACrash) {
  std::string text;
  for (int i = 0; i < 100; ++i) text += "[";
  for (int i = 0; i < 100; ++i) text += "]";
  EXPECT_THROW((void)parse_yaml(text, "deep.yaml"), FileError);
}

TEST(Value, NumbersAreWrittenToReadBackExactly) {
  for (double x : {0.1, 1.0 / 3.0, 5e-3 * 3, 1e-300, -2.5e17}) {
    const Value v = Value::number(x);
    EXPECT_EQ(std::stod(v.scalar()), x) << v.scalar();
    EXPECT_EQ(v.scalar_kind(), Value::Scalar::number);
  }
  EXPECT_EQ(Value::integer(-7).scalar(), "-7");
  EXPECT_EQ(Value::boolean(true).scalar(), "true");
}

TEST(Value, SetReplacesAndEraseRemoves) {
  Value v;
  v.set("a", Value::text("1"));
  v.set("b", Value::text("2"));
  v.set("a", Value::text("3"));
  EXPECT_EQ(v.size(), 2u);
  EXPECT_EQ(v.find("a")->scalar(), "3");
  v.erase("a");
  EXPECT_FALSE(v.has("a"));
}

}  // namespace
