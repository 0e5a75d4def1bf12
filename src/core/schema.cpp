#include "nde5d/core/schema.hpp"

#include <cmath>
#include <numbers>

#include "nde5d/core/angles.hpp"

namespace nde5d::schema {

namespace {

std::string shown(double x) { return to_flow_text(Value::number(x)); }

// A bound in a display unit; 180.00000000000003 deg shows as 180 deg.
std::string shown(double x, double scale, const std::string& unit) {
  double y = x * scale;
  if (scale != 1.0 && std::abs(y - std::round(y)) < 1e-9) y = std::round(y);
  return shown(y) + unit;
}

// A list of exactly N values, each through `element`.
template <size_t N, typename F>
auto fixed_list(const Value& v, const std::string& field, F&& element) {
  if (!v.is_list() || v.size() != N)
    throw OptionError(field,
                      "expected a list of " + std::to_string(N) + " numbers, got " +
                          (v.is_list() ? std::to_string(v.size()) : "'" + to_flow_text(v) + "'"));
  std::array<double, N> out{};
  for (size_t i = 0; i < N; ++i)
    out[i] = element(scalar_text(v.items()[i], field + "[" + std::to_string(i) + "]"),
                     field + "[" + std::to_string(i) + "]");
  return out;
}

Eigen::Vector3d triple(const Value& v, const std::string& field,
                       double (*element)(std::string_view, const std::string&)) {
  const auto a = fixed_list<3>(v, field, element);
  return {a[0], a[1], a[2]};
}

Eigen::Matrix3d checked_rotation(const Eigen::Matrix3d& R, const std::string& field) {
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!R.allFinite() || !(err <= 1e-6))
    throw OptionError(field,
                      "not a rigid transform: the rotation is not orthonormal (|R^T R - I| = " +
                          shown(err) + "; scale or shear?)");
  if (R.determinant() < 0)
    throw OptionError(field, "not a rigid transform: the rotation is a reflection (det -1)");
  return R;
}

Eigen::Matrix3d unit_quaternion(const Value& v, const std::string& field) {
  const auto q = fixed_list<4>(v, field, units::parse_number);
  const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  if (std::abs(quat.norm() - 1.0) > 1e-6)
    throw OptionError(field,
                      "must be a unit quaternion [w, x, y, z] (norm " + shown(quat.norm()) + ")");
  return quat.normalized().toRotationMatrix();
}

// The rotation keys parse_rotation and parse_pose share, in the order tried.
const std::vector<std::string> kRotationKeys = {"quaternion", "quat_wxyz", "rxyz",  "wpr",
                                                "abc",        "rpy",       "matrix"};

Eigen::Matrix3d rotation_entry(const std::string& key, const Value& v, const std::string& field) {
  if (key == "quaternion" || key == "quat_wxyz") return unit_quaternion(v, field);
  if (key == "matrix") {
    const auto m = fixed_list<9>(v, field, units::parse_number);
    Eigen::Matrix3d R;
    for (size_t r = 0; r < 3; ++r)
      for (size_t c = 0; c < 3; ++c) R(r, c) = m[3 * r + c];
    return checked_rotation(R, field);
  }
  const Eigen::Vector3d a = triple(v, field, units::parse_angle);
  if (key == "rxyz") return angles::from_thesis_rxyz(a);
  if (key == "abc") return angles::from_kuka_abc(a);
  return angles::from_fanuc_wpr(a);  // wpr and rpy: R = Rz(r) Ry(p) Rx(w)
}

}  // namespace

bool Range::contains(double x) const {
  return (is_lo_open ? x > lo : x >= lo) && (is_hi_open ? x < hi : x <= hi);
}

std::string Range::text(double scale, const std::string& unit) const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  std::string out;
  if (has_lo) out += (is_lo_open ? "> " : ">= ") + shown(lo, scale, unit);
  if (has_lo && has_hi) out += " and ";
  if (has_hi) out += (is_hi_open ? "< " : "<= ") + shown(hi, scale, unit);
  return out;
}

void Range::check(double x, const std::string& field) const {
  if (!contains(x)) throw OptionError(field, "must be " + text() + ", got " + shown(x));
}

std::string degrees_text(const Value& radians) {
  return shown(std::stod(radians.scalar()), 180.0 / std::numbers::pi, " deg");
}

const std::string& scalar_text(const Value& v, const std::string& field) {
  if (!v.is_scalar())
    throw OptionError(field, v.is_null()
                                 ? "has no value"
                                 : "expected a single value, got '" + to_flow_text(v) + "'");
  return v.scalar();
}

bool parse_bool(const Value& v, const std::string& field) {
  const std::string& t = scalar_text(v, field);
  if (t == "true" || t == "yes" || t == "on") return true;
  if (t == "false" || t == "no" || t == "off") return false;
  throw OptionError(field, "expected true or false, got '" + t + "'");
}

Eigen::Vector3d parse_point(const Value& v, const std::string& field) {
  return triple(v, field, units::parse_length);
}

Eigen::Vector3d parse_direction(const Value& v, const std::string& field) {
  Eigen::Vector3d d = triple(v, field, units::parse_number);
  if (d.norm() < 1e-12) throw OptionError(field, "must not be the zero vector");
  return d;
}

void check_keys(const Value& map, const std::string& field, const std::vector<std::string>& known) {
  if (!map.is_map())
    throw OptionError(field.empty() ? "job" : field,
                      "expected a mapping of options, got '" + to_flow_text(map) + "'");
  for (const auto& [key, value] : map.entries()) {
    (void)value;
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string names;
    for (const std::string& k : known) names += (names.empty() ? "" : ", ") + k;
    throw OptionError(field.empty() ? key : field + "." + key,
                      "unknown option (known: " + names + ")");
  }
}

Eigen::Matrix3d parse_rotation(const Value& v, const std::string& field) {
  check_keys(v, field, kRotationKeys);
  if (v.size() != 1)
    throw OptionError(field,
                      "give exactly one of quaternion, quat_wxyz, rxyz, wpr, abc, rpy, "
                      "matrix");
  const auto& [key, value] = v.entries().front();
  return rotation_entry(key, value, field + "." + key);
}

Pose parse_pose(const Value& v, const std::string& field) {
  Pose T = Pose::Identity();
  if (v.is_list()) {
    const auto m = fixed_list<16>(v, field, units::parse_number);
    Eigen::Matrix4d M;
    for (size_t r = 0; r < 4; ++r)
      for (size_t c = 0; c < 4; ++c) M(r, c) = m[4 * r + c];
    if (M.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
      throw OptionError(field, "not a rigid transform: the last row must be 0 0 0 1");
    T.linear() = checked_rotation(M.topLeftCorner<3, 3>(), field);
    T.translation() = M.topRightCorner<3, 1>();
    return T;
  }
  check_keys(v, field, {"xyz", "rpy", "rxyz", "quat_wxyz", "rotation"});
  int rotations = 0;
  for (const auto& [key, value] : v.entries()) {
    if (key == "xyz") {
      T.translation() = parse_point(value, field + ".xyz");
    } else {
      ++rotations;
      T.linear() = key == "rotation" ? parse_rotation(value, field + ".rotation")
                                     : rotation_entry(key, value, field + "." + key);
    }
  }
  if (rotations > 1) throw OptionError(field, "give at most one of rpy, rxyz, quat_wxyz, rotation");
  return T;
}

Value encode_vector(const Eigen::Vector3d& p) {
  return Value::list({Value::number(p.x()), Value::number(p.y()), Value::number(p.z())});
}

Value encode_pose(const Pose& T) {
  Value out = Value::list();
  const Eigen::Matrix4d& M = T.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out.push_back(Value::number(M(r, c)));
  return out;
}

Value encode_rotation(const Eigen::Matrix3d& R) {
  Value m = Value::list();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.push_back(Value::number(R(r, c)));
  Value out = Value::map();
  out.set("matrix", std::move(m));
  return out;
}

const Schema<Box>& box_schema() {
  static const Schema<Box> s = [] {
    Schema<Box> t;
    t.point("min", &Box::min_m, "Lower corner (world)").required();
    t.point("max", &Box::max_m, "Upper corner (world)").required();
    return t;
  }();
  return s;
}

}  // namespace nde5d::schema
