// Schemas: one table gives the decoder, the encoder and the docs rows.

#include "nde5d/core/schema.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "nde5d/core/angles.hpp"

namespace {

using nde5d::OptionError;
using nde5d::Pose;
using nde5d::Value;
using nde5d::schema::Range;
using nde5d::schema::Schema;

enum class Colour { red, green };

}  // namespace

template <>
struct nde5d::EnumNames<Colour> {
  static constexpr std::array<std::pair<Colour, std::string_view>, 2> names{
      {{Colour::red, "red"}, {Colour::green, "green"}}};
};

namespace {

struct Inner {
  int count = 3;
  double ratio = 0.5;
};

struct Toy {
  double length_m = 0.005;
  double angle_rad = std::numbers::pi / 6;
  Colour colour = Colour::red;
  bool is_on = true;
  unsigned seed = 1;
  std::optional<double> limit_m;
  Inner inner;
  std::optional<Inner> extra;
  std::vector<Inner> items;
  Pose T = Pose::Identity();
};

const Schema<Inner>& inner_schema() {
  static const Schema<Inner> s = [] {
    Schema<Inner> t;
    t.integer("count", &Inner::count, 1, 10, "How many");
    t.number("ratio", &Inner::ratio, Range::above_to(0, 1), "A fraction");
    return t;
  }();
  return s;
}

const Schema<Toy>& toy_schema() {
  static const Schema<Toy> s = [] {
    Schema<Toy> t;
    t.length("length", &Toy::length_m, Range::above(0), "A length");
    t.angle("angle", &Toy::angle_rad, Range::any(), "An angle");
    t.choice("colour", &Toy::colour, "A colour");
    t.boolean("on", &Toy::is_on, "A switch");
    t.integer("seed", &Toy::seed, 0, 4294967295, "A seed");
    t.length("limit", &Toy::limit_m, Range::at_least(0), "Optional");
    t.section("inner", &Toy::inner, inner_schema(), "Nested");
    t.section("extra", &Toy::extra, inner_schema(), "Optional nested");
    t.list("items", &Toy::items, inner_schema(), "A list");
    t.pose("pose", &Toy::T, "A pose");
    return t;
  }();
  return s;
}

Toy decode(const std::string& yaml) {
  return toy_schema().decode(nde5d::parse_yaml(yaml, "toy"), "toy", {});
}

std::string refused(const std::string& yaml) {
  try {
    (void)decode(yaml);
  } catch (const OptionError& e) {
    return e.field();
  }
  return "";
}

TEST(Schema, DecodesUnitsEnumsSectionsListsAndOptionals) {
  const Toy t = decode(
      "{length: 5 mm, angle: 30 deg, colour: green, on: off, seed: 9, limit: 2 cm,"
      " inner: {count: 4}, extra: {}, items: [{ratio: 0.25}, {count: 2}]}");
  EXPECT_DOUBLE_EQ(t.length_m, 0.005);
  EXPECT_DOUBLE_EQ(t.angle_rad, std::numbers::pi / 6);
  EXPECT_EQ(t.colour, Colour::green);
  EXPECT_FALSE(t.is_on);
  EXPECT_EQ(t.seed, 9u);
  ASSERT_TRUE(t.limit_m);
  EXPECT_DOUBLE_EQ(*t.limit_m, 0.02);
  EXPECT_EQ(t.inner.count, 4);
  EXPECT_DOUBLE_EQ(t.inner.ratio, 0.5);  // not given: the default
  ASSERT_TRUE(t.extra);
  EXPECT_EQ(t.extra->count, 3);
  ASSERT_EQ(t.items.size(), 2u);
  EXPECT_DOUBLE_EQ(t.items[0].ratio, 0.25);
}

TEST(Schema, EncodeThenDecodeIsTheIdentity) {
  const Toy t = decode(
      "{length: 0.1 in, angle: 17 deg, colour: green, limit: 3 mm, extra: {ratio: 0.3},"
      " items: [{count: 7}], pose: {xyz: [1 mm, 2, 3], rpy: [10 deg, 20 deg, 30 deg]}}");
  const Value encoded = toy_schema().encode(t);
  const Toy u = toy_schema().decode(encoded, "toy", {});
  EXPECT_EQ(toy_schema().encode(u), encoded);
  EXPECT_EQ(u.length_m, t.length_m);  // bit for bit
  EXPECT_EQ(u.T.matrix(), t.T.matrix());
  EXPECT_FALSE(toy_schema().encode(Toy{}).has("limit"));  // unset optionals are not written
}

TEST(Schema, BadValuesNameTheDottedField) {
  EXPECT_EQ(refused("{lenght: 1}"), "toy.lenght");
  EXPECT_EQ(refused("{length: -1}"), "toy.length");
  EXPECT_EQ(refused("{length: 1abc}"), "toy.length");
  EXPECT_EQ(refused("{colour: blue}"), "toy.colour");
  EXPECT_EQ(refused("{on: maybe}"), "toy.on");
  EXPECT_EQ(refused("{seed: 4294967298}"), "toy.seed");  // not wrapped to 2
  EXPECT_EQ(refused("{seed: -1}"), "toy.seed");
  EXPECT_EQ(refused("{inner: {ratio: 30 cm}}"), "toy.inner.ratio");  // plain numbers take no unit
  EXPECT_EQ(refused("{inner: {count: 2.5}}"), "toy.inner.count");
  EXPECT_EQ(refused("{items: [{count: 3}, {count: 11}]}"), "toy.items[1].count");
  EXPECT_EQ(refused("{inner: [1, 2]}"), "toy.inner");
  EXPECT_EQ(refused("{pose: {xyz: [1, 2]}}"), "toy.pose.xyz");
}

TEST(Schema, DocsRowsCarryKeysDefaultsAndRanges) {
  const auto rows = toy_schema().docs("toy");
  const auto row = [&](const std::string& key) {
    for (const auto& r : rows)
      if (r.key == key) return r;
    ADD_FAILURE() << key;
    return rows.front();
  };
  EXPECT_EQ(row("toy.length").default_text, "0.005");
  EXPECT_EQ(row("toy.length").range, "> 0");
  EXPECT_EQ(row("toy.angle").default_text, "30 deg");
  EXPECT_EQ(row("toy.colour").kind, "red | green");
  EXPECT_EQ(row("toy.limit").default_text, "");
  EXPECT_EQ(row("toy.inner.count").range, "1 .. 10");
  EXPECT_EQ(row("toy.items[].ratio").range, "> 0 and <= 1");
}

// One pose grammar: every spelling of one pose decodes to it.
TEST(PoseGrammar, EverySpellingOfOnePoseAgrees) {
  const Eigen::Vector3d rpy(0.1, -0.2, 0.3);
  Pose T = Pose::Identity();
  T.linear() = nde5d::angles::from_fanuc_wpr(rpy);
  T.translation() = Eigen::Vector3d(0.5, -0.25, 1.0);
  const Eigen::Quaterniond q(T.linear());
  const Eigen::Vector3d rxyz = nde5d::angles::to_thesis_rxyz(T.linear());
  std::vector<std::string> spellings = {
      "{xyz: [500 mm, -0.25, 1], rpy: [0.1, -0.2, 0.3]}",
      "{xyz: [0.5, -0.25, 1], rotation: {wpr: [0.1, -0.2, 0.3]}}",
      "{xyz: [0.5, -0.25, 1], quat_wxyz: [" + std::to_string(q.w()) + ", " + std::to_string(q.x()) +
          ", " + std::to_string(q.y()) + ", " + std::to_string(q.z()) + "]}",
      "{xyz: [0.5, -0.25, 1], rxyz: [" + std::to_string(rxyz.x()) + ", " +
          std::to_string(rxyz.y()) + ", " + std::to_string(rxyz.z()) + "]}",
      to_flow_text(nde5d::schema::encode_pose(T)),
  };
  for (const std::string& s : spellings) {
    const Pose P = nde5d::schema::parse_pose(nde5d::parse_yaml(s, "pose"), "pose");
    EXPECT_LT((P.matrix() - T.matrix()).norm(), 1e-5) << s;
  }
}

TEST(PoseGrammar, BadPosesAreRefused) {
  const auto refused_pose = [](const std::string& s) {
    try {
      (void)nde5d::schema::parse_pose(nde5d::parse_yaml(s, "pose"), "pose");
    } catch (const OptionError& e) {
      return e.field();
    }
    return std::string();
  };
  EXPECT_EQ(refused_pose("{xyz: [0, 0, 0], quat_wxyz: [1, 1, 0, 0]}"), "pose.quat_wxyz");
  EXPECT_EQ(refused_pose("{rpy: [0, 0, 0], rxyz: [0, 0, 0]}"), "pose");
  EXPECT_EQ(refused_pose("[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2]"), "pose");
  EXPECT_EQ(refused_pose("[2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]"), "pose");
  EXPECT_EQ(refused_pose("{xyz: [0, 0, 0], abc: [0, 0]}"), "pose.abc");
  EXPECT_EQ(refused_pose("{xyzw: [0, 0, 0]}"), "pose.xyzw");
}

TEST(OptionError, ContextIsAPrefixNeverARewrite) {
  const OptionError e("spatial.alpha", "must be >= 0.25, got 0.1");
  const OptionError f = e.within("reconstruct.filters").in_file("job.yaml");
  EXPECT_EQ(f.field(), "reconstruct.filters.spatial.alpha");
  EXPECT_EQ(f.message(), e.message());
  EXPECT_STREQ(f.what(), "job.yaml: reconstruct.filters.spatial.alpha: must be >= 0.25, got 0.1");
  EXPECT_EQ(OptionError("[2].size", "x").within("plan.approaches").field(),
            "plan.approaches[2].size");
}

}  // namespace
