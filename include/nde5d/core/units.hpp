#pragma once
// Units live at the file-format edge: the job file may say `standoff: 5 mm`,
// the library only ever sees metres and radians.

#include <string>
#include <string_view>

namespace nde5d::units {

/// Metres per one of the named length unit: m, mm, cm, in (also inch, ft).
/// Throws InputError naming the unit if unknown.
double length_scale(std::string_view unit);

/// length_scale for an option: throws OptionError(field) if `unit` is unknown.
double length_scale(std::string_view unit, const std::string& field);

/// Parses "0.005", "5 mm", "5mm", "0.2 in" into metres. `field` names the
/// option in errors. Throws OptionError on a malformed number or unit.
double parse_length(std::string_view text, const std::string& field);

/// Parses "0.5", "30 deg", "0.5 rad" into radians (a bare number is radians).
double parse_angle(std::string_view text, const std::string& field);

/// Parses "10", "10 s", "500 ms", "10 us", "2 min" into seconds (a bare number is seconds).
double parse_duration(std::string_view text, const std::string& field);

/// Parses "250", "250 Hz", "1 kHz", "100 MHz" into hertz (a bare number is hertz).
double parse_frequency(std::string_view text, const std::string& field);

/// "50 mm/s", "0.05 m/s" or a plain number of m/s. Throws OptionError(field).
double parse_speed(std::string_view text, const std::string& field);

/// "2.5 m/s^2", "500 mm/s^2" or a plain number of m/s². Throws OptionError(field).
double parse_acceleration(std::string_view text, const std::string& field);

/// "99.5 %" or a plain fraction "0.995" (a bare number is a fraction, not
/// a percentage). Throws OptionError(field).
double parse_fraction(std::string_view text, const std::string& field);

/// A plain finite number: "0.3", "1e-3". Units are refused ("30 cm" is not a
/// ratio), and so is trailing text ("1abc"). Throws OptionError(field).
double parse_number(std::string_view text, const std::string& field);

/// A whole number within [lo, hi], range-checked before any narrowing
/// ("4294967298" is refused for a 32-bit field, never wrapped to 2).
/// Throws OptionError(field).
long long parse_integer(std::string_view text, const std::string& field, long long lo,
                        long long hi);

}  // namespace nde5d::units
