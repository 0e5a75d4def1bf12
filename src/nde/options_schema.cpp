#include "nde5d/nde/options_schema.hpp"

#include "nde5d/core/units.hpp"

namespace nde5d::nde {

using schema::Range;
using schema::Schema;

namespace {

const Schema<ArrayElement>& array_element_schema() {
  static const Schema<ArrayElement> s = [] {
    Schema<ArrayElement> t;
    t.text("channel", &ArrayElement::channel, "The element's column in the readings").required();
    t.point("at", &ArrayElement::at,
            "Where it sits on the probe face, in the tool frame (tool x along the row, y across)")
        .required();
    return t;
  }();
  return s;
}

const Schema<ArrayProbe>& array_probe_schema() {
  static const Schema<ArrayProbe> s = [] {
    Schema<ArrayProbe> t;
    t.list("elements", &ArrayProbe::elements, array_element_schema(),
           "The array's elements: each sample is placed where the axis through it meets the part")
        .required();
    t.boolean("subtract_mean", &ArrayProbe::subtract_mean,
              "Subtract from each sample the mean of its reading's elements (common-mode "
              "lift-off and drift)");
    return t;
  }();
  return s;
}

const Schema<SimulatedArray>& simulated_array_schema() {
  static const Schema<SimulatedArray> s = [] {
    Schema<SimulatedArray> t;
    t.integer("elements", &SimulatedArray::elements, 1, 1024, "How many coils");
    t.length("pitch", &SimulatedArray::pitch_m, Range::above(0),
             "Between neighbouring coils, along tool y (across the row)");
    return t;
  }();
  return s;
}

}  // namespace

const Schema<FuseOptions>& fuse_options_schema() {
  static const Schema<FuseOptions> s = [] {
    Schema<FuseOptions> t;
    t.text("value", &FuseOptions::value,
           "The channel imaged (a readings column); empty: the first channel");
    Schema<FuseOptions>::Field f{
        "clock_offset",
        "duration (s) | estimate",
        "",
        "How far the readings' clock runs ahead of the poses': a reading stamped t was taken at "
        "pose time t - offset; `estimate` finds it from the trigger or from rows scanned both ways",
        [](const Value& v, FuseOptions& o, const std::string& field, const schema::Context&) {
          const std::string& text = schema::scalar_text(v, field);
          if (text == "estimate") {
            o.clock_offset_s.reset();
            return;
          }
          o.clock_offset_s = units::parse_duration(text, field);
        },
        [](const FuseOptions& o) -> std::optional<Value> {
          return o.clock_offset_s ? Value::number(*o.clock_offset_s) : Value::text("estimate");
        }};
    t.field(std::move(f));
    t.length("standoff", &FuseOptions::standoff_m, Range::at_least(0),
             "Planned distance from the TCP to the surface along the probe's axis");
    t.length("standoff_tolerance", &FuseOptions::standoff_tolerance_m, Range::above(0),
             "A reading whose measured standoff is farther than this from plan is in the air");
    t.duration("max_pose_gap", &FuseOptions::max_pose_gap_s, Range::above(0),
               "Readings inside a longer gap of the pose log are set aside");
    t.length("pose_noise", &FuseOptions::pose_noise_m, Range::at_least(0),
             "The pose log's own position noise (1 sigma), in each reading's uncertainty");
    t.duration("timing_jitter", &FuseOptions::timing_jitter_s, Range::at_least(0),
               "The clocks' jitter (1 sigma), times the probe's speed in each uncertainty");
    t.choice("detrend", &FuseOptions::detrend,
             "Drift out of the imaged value: per row its median, a robust line or a robust "
             "polynomial along the row (row_poly), or a robust plane per segment (needs the "
             "toolpath)");
    t.integer("detrend_degree", &FuseOptions::detrend_degree, 1, 6,
              "detrend: row_poly's degree along the row");
    t.section("array", &FuseOptions::array, array_probe_schema(),
              "An array probe: its elements are imaged, each at its place on the probe face");
    t.check([](const FuseOptions& o, const std::string&) { o.validate(); });
    return t;
  }();
  return s;
}

const Schema<Normalization>& normalization_schema() {
  static const Schema<Normalization> s = [] {
    Schema<Normalization> t;
    t.choice("limits", &Normalization::limits,
             "What the colormap's ends stand for: percentiles of the values, their min and max, "
             "or low and high as given");
    t.number("low_percentile", &Normalization::low_percentile, Range::closed(0, 100),
             "limits: percentile, the low end");
    t.number("high_percentile", &Normalization::high_percentile, Range::closed(0, 100),
             "limits: percentile, the high end");
    t.number("low", &Normalization::low, Range::any(), "limits: fixed, the low end");
    t.number("high", &Normalization::high, Range::any(), "limits: fixed, the high end");
    t.choice("colormap", &Normalization::colormap,
             "tof is the time-of-flight palette: jet reversed, near red, far blue");
    Schema<Normalization>::Field f{
        "no_data",
        "[r, g, b] 0..255",
        "",
        "The colour of cells and vertices without data",
        [](const Value& v, Normalization& n, const std::string& field, const schema::Context&) {
          if (!v.is_list() || v.items().size() != 3)
            throw OptionError(field, "must be [r, g, b], each 0 .. 255");
          for (size_t k = 0; k < 3; ++k)
            n.no_data[k] = static_cast<std::uint8_t>(
                units::parse_integer(schema::scalar_text(v.items()[k], field), field, 0, 255));
        },
        [](const Normalization& n) -> std::optional<Value> {
          return Value::list({Value::integer(n.no_data[0]), Value::integer(n.no_data[1]),
                              Value::integer(n.no_data[2])});
        }};
    t.field(std::move(f));
    t.check([](const Normalization& n, const std::string&) { n.validate(); });
    return t;
  }();
  return s;
}

namespace {

const Schema<Defect>& defect_schema() {
  static const Schema<Defect> s = [] {
    Schema<Defect> t;
    t.choice("type", &Defect::kind, "What it is");
    t.point("at", &Defect::at, "Where, near the surface (snapped onto it)").required();
    t.length("diameter", &Defect::diameter_m, Range::above(0),
             "Hole and inclusion diameter; a delamination's major axis");
    t.length("width", &Defect::width_m, Range::at_least(0),
             "A delamination's minor axis (0: a circle)");
    t.length("depth", &Defect::depth_m, Range::at_least(0), "Below the surface");
    t.length("length", &Defect::length_m, Range::above(0), "A crack's length on the surface");
    t.direction("direction", &Defect::direction,
                "A crack's line, a delamination's major axis (projected on the surface)");
    return t;
  }();
  return s;
}

const Schema<Gate>& gate_schema() {
  static const Schema<Gate> s = [] {
    Schema<Gate> t;
    t.text("name", &Gate::name, "The gate's name: its features are <name>_amp, _db, _tof, _energy")
        .required();
    t.duration("start", &Gate::start_s, Range::any(),
               "Where it opens: after the pulse, or after the followed gate's echo");
    t.duration("width", &Gate::width_s, Range::above(0), "How long it stays open");
    t.number("threshold", &Gate::threshold, Range::closed(0, 100),
             "% of full-screen height an echo must reach");
    t.choice("mode", &Gate::mode, "Which polarity counts: |x|, x, or -x");
    t.choice("tof", &Gate::tof, "Time of flight at the threshold crossing or at the peak");
    t.text("follow", &Gate::follow,
           "An earlier gate (on the front-wall echo) this one starts from; gives <name>_depth");
    return t;
  }();
  return s;
}

const Schema<AScanSimulation>& ascan_simulation_schema() {
  static const Schema<AScanSimulation> s = [] {
    Schema<AScanSimulation> t;
    t.integer("samples", &AScanSimulation::samples, 8, 65536, "Samples per A-scan");
    t.frequency("sample_rate", &AScanSimulation::sample_rate_hz, Range::above(0), "Digitiser rate");
    t.duration("delay", &AScanSimulation::delay_s, Range::any(),
               "The first sample's time after the pulse");
    t.frequency("frequency", &AScanSimulation::frequency_hz, Range::above(0),
                "The probe's centre frequency");
    t.number("bandwidth", &AScanSimulation::bandwidth, Range::above(0),
             "-6 dB bandwidth over the centre frequency");
    t.speed("velocity", &AScanSimulation::velocity_mps, Range::above(0),
            "Sound velocity in the part");
    t.speed("water_velocity", &AScanSimulation::water_velocity_mps, Range::above(0),
            "Sound velocity in the couplant (the standoff's water path)");
    t.length("thickness", &AScanSimulation::thickness_m, Range::above(0),
             "The part's wall thickness (the back-wall echo)");
    return t;
  }();
  return s;
}

}  // namespace

const Schema<AScanSetup>& ascan_setup_schema() {
  static const Schema<AScanSetup> s = [] {
    Schema<AScanSetup> t;
    t.frequency("sample_rate", &AScanSetup::sample_rate_hz, Range::above(0), "Digitiser rate");
    t.duration("delay", &AScanSetup::delay_s, Range::any(),
               "The first sample's time after the pulse");
    t.speed("velocity", &AScanSetup::velocity_mps, Range::above(0),
            "Sound velocity in the part (depth from time of flight)");
    t.number("reference", &AScanSetup::reference_percent, Range::above(0),
             "0 dB: this % of full-screen height");
    t.list("gates", &AScanSetup::gates, gate_schema(),
           "The gates, in order (a gate may follow one before it)");
    t.check([](const AScanSetup& a, const std::string&) { a.validate(); });
    return t;
  }();
  return s;
}

const Schema<SimulateOptions>& simulate_options_schema() {
  static const Schema<SimulateOptions> s = [] {
    Schema<SimulateOptions> t;
    t.speed("scan_speed", &SimulateOptions::scan_speed_mps, Range::above(0),
            "TCP speed along a surface row");
    t.speed("transit_speed", &SimulateOptions::transit_speed_mps, Range::above(0),
            "TCP speed on every other move");
    t.frequency("pose_rate", &SimulateOptions::pose_rate_hz, Range::above(0),
                "The pose log's rate");
    t.frequency("reading_rate", &SimulateOptions::reading_rate_hz, Range::above(0),
                "The instrument's rate");
    t.length("standoff", &SimulateOptions::standoff_m, Range::at_least(0),
             "The toolpath's planned standoff (lift-off is measured from it)");
    t.length("footprint", &SimulateOptions::footprint_m, Range::above(0),
             "The probe's footprint radius: a defect's response falls off beyond its edge as a "
             "Gaussian of this width");
    t.length("attenuation", &SimulateOptions::attenuation_m, Range::above(0),
             "Depth at which a defect's response falls to 1/e");
    t.length("liftoff", &SimulateOptions::liftoff_m, Range::above(0),
             "Eddy current: extra lift-off at which the signal falls to 1/e");
    t.number("noise", &SimulateOptions::noise, Range::at_least(0),
             "1 sigma, in units of a full defect response");
    t.duration("clock_offset", &SimulateOptions::clock_offset_s, Range::any(),
               "The readings' clock runs this far ahead of the poses'");
    t.duration("jitter", &SimulateOptions::jitter_s, Range::at_least(0),
               "1 sigma on each reading's time stamp");
    t.length("pose_noise", &SimulateOptions::pose_noise_m, Range::at_least(0),
             "1 sigma on each logged position");
    t.number("dropout", &SimulateOptions::dropout, Range::from_below(0, 1),
             "Fraction of readings lost");
    t.boolean("trigger", &SimulateOptions::has_trigger,
              "Write the acquisition trigger column (1 along a surface row)");
    t.integer("seed", &SimulateOptions::seed, 0, 9007199254740991LL, "Seeds every random draw");
    t.list("defects", &SimulateOptions::defects, defect_schema(), "Defects under the surface");
    t.section("ascans", &SimulateOptions::ascans, ascan_simulation_schema(),
              "Ultrasonic A-scans too (ascans.npy, ascan_t.csv)");
    t.section("array", &SimulateOptions::array, simulated_array_schema(),
              "An eddy-current array too: channels ec_0 ... ec_<n-1>");
    t.check([](const SimulateOptions& o, const std::string&) { o.validate(); });
    return t;
  }();
  return s;
}

}  // namespace nde5d::nde
