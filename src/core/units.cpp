#include "nde5d/core/units.hpp"

#include <charconv>
#include <cmath>
#include <numbers>

#include "nde5d/core/error.hpp"

namespace nde5d::units {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Splits "5 mm" into 5 and "mm"; the unit may be empty.
std::pair<double, std::string_view> split_number(std::string_view text, const std::string& field) {
  text = trim(text);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end == text.data())
    throw OptionError(field, "expected a number, got '" + std::string(text) + "'");
  if (!std::isfinite(value))
    throw OptionError(field, "expected a finite number, got '" + std::string(text) + "'");
  return {value, trim(text.substr(static_cast<size_t>(end - text.data())))};
}

}  // namespace

double length_scale(std::string_view unit) {
  if (unit == "m") return 1.0;
  if (unit == "mm") return 1e-3;
  if (unit == "cm") return 1e-2;
  if (unit == "in" || unit == "inch") return 0.0254;
  if (unit == "ft") return 0.3048;
  throw InputError("unknown length unit '" + std::string(unit) +
                   "' (expected m, mm, cm, in or ft)");
}

double length_scale(std::string_view unit, const std::string& field) {
  try {
    return length_scale(unit);
  } catch (const InputError& e) {
    throw OptionError(field, e.what());
  }
}

double parse_length(std::string_view text, const std::string& field) {
  const auto [value, unit] = split_number(text, field);
  if (unit.empty()) return value;
  try {
    return value * length_scale(unit);
  } catch (const InputError& e) {
    throw OptionError(field, e.what());
  }
}

double parse_angle(std::string_view text, const std::string& field) {
  const auto [value, unit] = split_number(text, field);
  if (unit.empty() || unit == "rad") return value;
  if (unit == "deg") return value * std::numbers::pi / 180.0;
  throw OptionError(field, "unknown angle unit '" + std::string(unit) + "' (expected rad or deg)");
}

double parse_duration(std::string_view text, const std::string& field) {
  const auto [value, unit] = split_number(text, field);
  if (unit.empty() || unit == "s") return value;
  if (unit == "ms") return value * 1e-3;
  if (unit == "us" || unit == "\u00b5s") return value * 1e-6;
  if (unit == "min") return value * 60.0;
  throw OptionError(field,
                    "unknown time unit '" + std::string(unit) + "' (expected s, ms, us or min)");
}

double parse_frequency(std::string_view text, const std::string& field) {
  const auto [value, unit] = split_number(text, field);
  if (unit.empty() || unit == "Hz") return value;
  if (unit == "kHz") return value * 1e3;
  if (unit == "MHz") return value * 1e6;
  throw OptionError(field,
                    "unknown frequency unit '" + std::string(unit) + "' (expected Hz, kHz or MHz)");
}

double parse_speed(std::string_view text, const std::string& field) {
  const auto [value, unit] = split_number(text, field);
  if (unit.empty()) return value;
  const size_t slash = unit.find('/');
  if (slash == std::string_view::npos || trim(unit.substr(slash + 1)) != "s")
    throw OptionError(field, "unknown speed unit '" + std::string(unit) +
                                 "' (expected m/s, mm/s, cm/s, in/s or ft/s)");
  try {
    return value * length_scale(trim(unit.substr(0, slash)));
  } catch (const InputError& e) {
    throw OptionError(field, e.what());
  }
}

double parse_acceleration(std::string_view text, const std::string& field) {
  const auto [value, unit] = split_number(text, field);
  if (unit.empty()) return value;
  const size_t slash = unit.find('/');
  const std::string_view per = slash == std::string_view::npos ? "" : trim(unit.substr(slash + 1));
  if (per != "s^2" && per != "s2" && per != "s²")
    throw OptionError(field, "unknown acceleration unit '" + std::string(unit) +
                                 "' (expected m/s^2, mm/s^2, ...)");
  try {
    return value * length_scale(trim(unit.substr(0, slash)));
  } catch (const InputError& e) {
    throw OptionError(field, e.what());
  }
}

double parse_fraction(std::string_view text, const std::string& field) {
  const auto [value, unit] = split_number(text, field);
  if (unit.empty()) return value;
  if (unit == "%") return value / 100.0;
  throw OptionError(field,
                    "unknown unit '" + std::string(unit) +
                        "' (expected a fraction such as 0.995 or a percentage such as 99.5 %)");
}

double parse_number(std::string_view text, const std::string& field) {
  const auto [value, unit] = split_number(text, field);
  if (!unit.empty())
    throw OptionError(field,
                      "expected a plain number (no unit), got '" + std::string(trim(text)) + "'");
  return value;
}

long long parse_integer(std::string_view text, const std::string& field, long long lo,
                        long long hi) {
  const std::string_view t = trim(text);
  long long value = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (ec == std::errc::result_out_of_range || (ec == std::errc() && (value < lo || value > hi)))
    throw OptionError(field, "must be a whole number in " + std::to_string(lo) + " .. " +
                                 std::to_string(hi) + ", got '" + std::string(t) + "'");
  if (ec != std::errc() || end != t.data() + t.size())
    throw OptionError(field, "expected a whole number, got '" + std::string(t) + "'");
  return value;
}

}  // namespace nde5d::units
