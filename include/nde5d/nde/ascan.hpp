#pragma once
// A-scans (docs/nde.md, "A-scans"): one waveform per reading, read from a
// .npy array with its time stamps, and the features gates take from them
// (peak amplitude, time of flight, energy, depth below the surface), which
// fusion then places like any other channel.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nde5d/core/enum_names.hpp"
#include "nde5d/nde/logs.hpp"

namespace nde5d::nde {

/// Waveforms, row-major: count x samples, in the file's units.
struct AScans {
  size_t count = 0, samples = 0;
  std::vector<float> data;
  /// Full-screen height in the file's units: 127 (int8), 32767 (int16), 1 (float32).
  double full_scale = 1.0;
  std::string dtype;  ///< as the header gives it: <i1, <i2, <f4
  [[nodiscard]] const float* row(size_t k) const { return data.data() + k * samples; }
};

/// Reads a .npy (version 1, 2 or 3) of shape (count, samples), C order,
/// int8, int16 or float32, little-endian. Throws FileError naming `source`
/// for another shape, type or order, a bad header, or a size that does not
/// match it (both sizes given).
AScans parse_npy(std::string_view bytes, const std::string& source);

/// The bytes per value of the .npy whose first bytes (its header at least)
/// are `head`: 1, 2, 4 or 8, or 0 for a type parse_npy does not read. Throws
/// FileError naming `source` for a bad or truncated header.
size_t npy_item_bytes(std::string_view head, const std::string& source);

/// The A-scans' time stamps: a CSV with a `t` column (s), or a .npy of
/// float64 or float32 of shape (count,) or (count, 1). Throws FileError.
std::vector<double> parse_ascan_times(std::string_view bytes, const std::string& source);

/// A .npy of an (rows, cols) array (float32 or int16 when `as_int16`), as
/// the simulator and the C-scan write it.
std::string npy_bytes(const std::vector<float>& values, size_t rows, size_t cols,
                      bool as_int16 = false);

enum class GateMode { absolute, positive, negative };
enum class TimeOfFlight { crossing, peak };

/// A window on the waveform: [start, start + width] after the waveform's
/// own start (its first sample at `delay`), or after another gate's time of
/// flight (`follow`: an interface gate on the front-wall echo, so a changing
/// water path does not move this gate).
struct Gate {
  std::string name;
  double start_s = 0.0, width_s = 1e-6;
  double threshold = 20.0;  ///< % of full-screen height
  GateMode mode = GateMode::absolute;
  TimeOfFlight tof = TimeOfFlight::peak;
  std::string follow;  ///< empty: from the waveform's start
};

struct AScanSetup {
  double sample_rate_hz = 100e6;
  double delay_s = 0.0;             ///< the first sample's time after the pulse
  double velocity_mps = 2950.0;     ///< the material's sound velocity
  double reference_percent = 80.0;  ///< 0 dB: this % of full-screen height
  std::vector<Gate> gates;
  /// Throws OptionError naming the field (gates[1].follow, ...).
  void validate() const;
};

/// Every gate's features as readings (stamped with `times`), channels
/// `<gate>_amp` (% FSH), `<gate>_db`, `<gate>_tof` (s after the pulse),
/// `<gate>_energy` (% FSH squared times seconds), and for a gate that
/// follows another `<gate>_depth` (m below the surface: velocity times half
/// the time after the followed gate's echo). A gate with no sample over its
/// threshold has NaN time of flight and depth (its amplitude is still the
/// peak in it). Throws InputError when the counts differ.
Readings gate_features(const AScans& scans, const std::vector<double>& times,
                       const AScanSetup& setup);

}  // namespace nde5d::nde

template <>
struct nde5d::EnumNames<nde5d::nde::GateMode> {
  static constexpr std::array<std::pair<nde5d::nde::GateMode, std::string_view>, 3> names{
      {{nde5d::nde::GateMode::absolute, "absolute"},
       {nde5d::nde::GateMode::positive, "positive"},
       {nde5d::nde::GateMode::negative, "negative"}}};
};
template <>
struct nde5d::EnumNames<nde5d::nde::TimeOfFlight> {
  static constexpr std::array<std::pair<nde5d::nde::TimeOfFlight, std::string_view>, 2> names{
      {{nde5d::nde::TimeOfFlight::crossing, "crossing"}, {nde5d::nde::TimeOfFlight::peak, "peak"}}};
};
