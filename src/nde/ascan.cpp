#include "nde5d/nde/ascan.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "nde5d/core/error.hpp"
#include "nde5d/core/text.hpp"
#include "nde5d/io/npy.hpp"

namespace nde5d::nde {

namespace {

using io::NpyHeader;

size_t item_size(const std::string& descr) {
  if (descr == "<i1" || descr == "|i1") return 1;
  if (descr == "<i2") return 2;
  if (descr == "<f4") return 4;
  if (descr == "<f8") return 8;
  return 0;
}

void check_size(std::string_view b, const NpyHeader& h, size_t items, const std::string& source) {
  const size_t want = h.data_offset + items * item_size(h.descr);
  if (b.size() != want)
    throw FileError(source,
                    cat("the header says ", std::to_string(items), " values of ", h.descr, " (",
                        std::to_string(want), " bytes with the header), the file has ",
                        std::to_string(b.size()), " bytes"));
}

template <class T>
T at(std::string_view b, size_t offset) {
  T v;
  std::memcpy(&v, b.data() + offset, sizeof(T));
  return v;
}

}  // namespace

size_t npy_item_bytes(std::string_view head, const std::string& source) {
  return item_size(io::parse_npy_header(head, source).descr);
}

AScans parse_npy(std::string_view b, const std::string& source) {
  const NpyHeader h = io::parse_npy_header(b, source);
  if (h.fortran) throw FileError(source, "is in Fortran order; write it in C order");
  if (h.shape.size() != 2) throw FileError(source, "an A-scan array has shape (readings, samples)");
  if (h.descr != "<i1" && h.descr != "|i1" && h.descr != "<i2" && h.descr != "<f4")
    throw FileError(source,
                    cat("dtype '", h.descr, "' is not int8, int16 or float32 (little-endian)"));
  AScans a;
  a.count = h.shape[0];
  a.samples = h.shape[1];
  a.dtype = h.descr;
  if (a.samples == 0 || a.count == 0) throw FileError(source, "holds no A-scans");
  if (a.count > (size_t{1} << 40) / a.samples) throw FileError(source, "is too large");
  check_size(b, h, a.count * a.samples, source);
  a.data.resize(a.count * a.samples);
  const size_t o = h.data_offset;
  if (item_size(h.descr) == 1) {
    a.full_scale = 127;
    for (size_t k = 0; k < a.data.size(); ++k)
      a.data[k] = static_cast<float>(at<std::int8_t>(b, o + k));
  } else if (h.descr == "<i2") {
    a.full_scale = 32767;
    for (size_t k = 0; k < a.data.size(); ++k)
      a.data[k] = static_cast<float>(at<std::int16_t>(b, o + 2 * k));
  } else {
    a.full_scale = 1.0;
    std::memcpy(a.data.data(), b.data() + o, a.data.size() * 4);
  }
  return a;
}

std::vector<double> parse_ascan_times(std::string_view b, const std::string& source) {
  if (b.substr(0, 6) != "\x93NUMPY") {
    return parse_times_csv(b, source);
  }
  const NpyHeader h = io::parse_npy_header(b, source);
  if (h.fortran && h.shape.size() > 1) throw FileError(source, "is in Fortran order");
  if (!(h.shape.size() == 1 || (h.shape.size() == 2 && h.shape[1] == 1)))
    throw FileError(source, "A-scan times have shape (readings,)");
  if (h.descr != "<f8" && h.descr != "<f4")
    throw FileError(source, cat("dtype '", h.descr, "' is not float64 or float32"));
  check_size(b, h, h.shape[0], source);
  std::vector<double> t(h.shape[0]);
  for (size_t k = 0; k < t.size(); ++k)
    t[k] = h.descr == "<f8" ? at<double>(b, h.data_offset + 8 * k)
                            : static_cast<double>(at<float>(b, h.data_offset + 4 * k));
  return t;
}

std::string npy_bytes(const std::vector<float>& values, size_t rows, size_t cols, bool as_int16) {
  std::string out =
      io::npy_header_bytes(as_int16 ? "'<i2'" : "'<f4'",
                           cat("(", std::to_string(rows), ", ", std::to_string(cols), ")"));
  out.reserve(out.size() + values.size() * (as_int16 ? 2 : 4));
  for (float v : values) {
    if (as_int16) {
      const auto i = static_cast<std::int16_t>(std::clamp(std::lround(v), -32768L, 32767L));
      out.append(reinterpret_cast<const char*>(&i), 2);
    } else {
      out.append(reinterpret_cast<const char*>(&v), 4);
    }
  }
  return out;
}

void AScanSetup::validate() const {
  if (!(sample_rate_hz > 0) || !std::isfinite(sample_rate_hz))
    throw OptionError("sample_rate", "must be a positive frequency");
  if (!std::isfinite(delay_s)) throw OptionError("delay", "must be a time");
  if (!(velocity_mps > 0) || !std::isfinite(velocity_mps))
    throw OptionError("velocity", "must be a positive speed");
  if (!(reference_percent > 0)) throw OptionError("reference", "must be a positive % of FSH");
  if (gates.empty()) throw OptionError("gates", "needs at least one gate");
  for (size_t k = 0; k < gates.size(); ++k) {
    const Gate& g = gates[k];
    const std::string f = cat("gates[", std::to_string(k), "].");
    if (g.name.empty()) throw OptionError(f + "name", "is required");
    for (size_t j = 0; j < k; ++j)
      if (gates[j].name == g.name)
        throw OptionError(f + "name", cat("'", g.name, "' is used twice"));
    if (!(g.width_s > 0)) throw OptionError(f + "width", "must be a positive time");
    if (!(g.threshold >= 0 && g.threshold <= 100))
      throw OptionError(f + "threshold", "must be 0 .. 100 % of full-screen height");
    if (!g.follow.empty()) {
      bool before = false;
      for (size_t j = 0; j < k; ++j) before = before || gates[j].name == g.follow;
      if (!before) throw OptionError(f + "follow", cat("'", g.follow, "' is not a gate before it"));
    }
  }
}

namespace {

struct GateResult {
  double amp = 0, tof = std::numeric_limits<double>::quiet_NaN(), energy = 0;
};

GateResult measure(const float* x, size_t n, const AScanSetup& s, const Gate& g, double from_s,
                   double full_scale) {
  GateResult r;
  const double fs = s.sample_rate_hz;
  const double a = from_s + g.start_s, b = a + g.width_s;
  const long i0 = std::max(0L, static_cast<long>(std::ceil((a - s.delay_s) * fs)));
  const long i1 =
      std::min(static_cast<long>(n) - 1, static_cast<long>(std::floor((b - s.delay_s) * fs)));
  if (i1 < i0) return r;
  auto value = [&](long i) {
    const double v = 100.0 * x[i] / full_scale;
    return g.mode == GateMode::absolute ? std::abs(v) : g.mode == GateMode::positive ? v : -v;
  };
  long peak = i0, crossing = -1;
  double energy = 0;
  for (long i = i0; i <= i1; ++i) {
    const double v = value(i);
    if (v > value(peak)) peak = i;
    if (crossing < 0 && v >= g.threshold) crossing = i;
    const double p = 100.0 * x[i] / full_scale;
    energy += p * p;
  }
  r.amp = std::max(0.0, value(peak));
  r.energy = energy / fs;
  if (crossing < 0) return r;
  auto time = [&](double i) { return s.delay_s + i / fs; };
  if (g.tof == TimeOfFlight::crossing) {
    double at = static_cast<double>(crossing);
    if (crossing > i0) {  // linear between the samples either side of the threshold
      const double lo = value(crossing - 1), hi = value(crossing);
      if (hi > lo) at = static_cast<double>(crossing) - (hi - g.threshold) / (hi - lo);
    }
    r.tof = time(at);
  } else {
    double at = static_cast<double>(peak);
    if (peak > i0 && peak < i1) {  // a parabola through the peak and its neighbours
      const double l = value(peak - 1), c = value(peak), h = value(peak + 1);
      const double den = l - 2 * c + h;
      if (den < 0) at += 0.5 * (l - h) / den;
    }
    r.tof = time(at);
  }
  return r;
}

}  // namespace

Readings gate_features(const AScans& scans, const std::vector<double>& times,
                       const AScanSetup& setup) {
  setup.validate();
  if (times.size() != scans.count)
    throw InputError(cat("fuse: ", std::to_string(scans.count), " A-scans but ",
                         std::to_string(times.size()), " time stamps"));
  Readings r;
  r.t_s = times;
  for (const Gate& g : setup.gates) {
    for (const char* f : {"_amp", "_db", "_tof", "_energy"}) r.channels.push_back(g.name + f);
    if (!g.follow.empty()) r.channels.push_back(g.name + "_depth");
  }
  const size_t nc = r.channels.size();
  r.values.assign(scans.count * nc, 0.0);
  r.line.resize(scans.count);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, scans.count), [&](const auto& range) {
    std::vector<GateResult> found;  // per A-scan, each gate's, for the gates that follow it
    for (size_t k = range.begin(); k != range.end(); ++k) {
      r.line[k] = k;
      found.clear();
      double* out = &r.values[k * nc];
      for (const Gate& g : setup.gates) {
        double from = 0.0, followed = 0.0;
        if (!g.follow.empty()) {
          for (size_t j = 0; j < found.size(); ++j)
            if (setup.gates[j].name == g.follow) followed = found[j].tof;
          from = followed;
        }
        const GateResult m = std::isfinite(from) ? measure(scans.row(k), scans.samples, setup, g,
                                                           from, scans.full_scale)
                                                 : GateResult{};
        found.push_back(m);
        *out++ = m.amp;
        *out++ = 20.0 * std::log10(std::max(m.amp, 1e-6) / setup.reference_percent);
        *out++ = m.tof;
        *out++ = m.energy;
        if (!g.follow.empty()) *out++ = setup.velocity_mps * (m.tof - followed) / 2;
      }
    }
  });
  return r;
}

}  // namespace nde5d::nde
