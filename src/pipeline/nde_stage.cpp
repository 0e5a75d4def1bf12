#include "nde5d/pipeline/nde_stage.hpp"

#include <charconv>
#include <cstdio>
#include <future>
#include <utility>

#include "job_schema.hpp"
#include "job_tree.hpp"
#include "nde5d/core/units.hpp"
#include "nde5d/io/mesh_io.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/timing.hpp"
#include "nde5d/nde/ascan.hpp"
#include "nde5d/nde/formats.hpp"
#include "nde5d/nde/logs.hpp"
#include "nde5d/nde/options_schema.hpp"
#include "nde5d/raycast/scene.hpp"
#include "stages.hpp"

namespace nde5d::pipeline {

namespace fs = std::filesystem;

namespace {

MeshSource decode_mesh(const Value& root, const schema::Context& ctx) {
  const Value* m = root.find("mesh");
  if (!m) throw OptionError("mesh.path", "is required (the part)");
  return mesh_source_schema().decode(*m, "mesh", ctx);
}

std::optional<fs::path> optional_toolpath(const Value& root, const schema::Context& ctx) {
  if (!root.has("toolpath")) return std::nullopt;
  return decode_toolpath(root, ctx);
}

Mesh read_part(const MeshSource& source, nlohmann::json& report) {
  Mesh mesh = io::read_mesh(source.path, {units::length_scale(source.units)});
  report["inputs"]["mesh"] = describe_input(source.path);
  return mesh;
}

// A binary file written or read in pieces; every failure names `name`.
class BinaryFile {
 public:
  BinaryFile(const fs::path& path, std::string name, const char* mode)
      : file_(std::fopen(path.c_str(), mode)), name_(std::move(name)) {
    if (!file_) throw FileError(name_, "cannot open");
  }
  BinaryFile(const BinaryFile&) = delete;
  BinaryFile& operator=(const BinaryFile&) = delete;
  ~BinaryFile() {
    if (file_) std::fclose(file_);
  }
  void write(const void* data, size_t bytes) {
    if (bytes && std::fwrite(data, 1, bytes, file_) != bytes)
      throw FileError(name_, "write failed");
  }
  void write(std::string_view bytes) { write(bytes.data(), bytes.size()); }
  /// False at the end of the file.
  bool read(void* data, size_t bytes) { return std::fread(data, 1, bytes, file_) == bytes; }
  void read_exactly(void* data, size_t bytes) {
    if (bytes && !read(data, bytes)) throw FileError(name_, "read failed");
  }
  void seek(size_t offset) {
    if (std::fseek(file_, static_cast<long>(offset), SEEK_SET) != 0)
      throw FileError(name_, "seek failed");
  }
  void close() {
    const bool ok = std::fclose(std::exchange(file_, nullptr)) == 0;
    if (!ok) throw FileError(name_, "write failed");
  }

 private:
  std::FILE* file_;
  std::string name_;
};

// Colours nde_points.ply's `count` records in place, a block at a time, by
// their stored values, and writes the header with the final count over the
// fixed-length one written first.
void colour_points_file(const fs::path& path, const std::string& name, const std::string& header,
                        size_t count, size_t record, const nde::Normalization& n,
                        const nde::ValueRange& range) {
  BinaryFile f(path, name, "r+b");
  f.seek(0);
  f.write(header);
  const size_t per_block = std::max<size_t>(1, (size_t{8} << 20) / record);
  std::vector<char> block;
  for (size_t done = 0; done < count; done += per_block) {
    const size_t k = std::min(per_block, count - done);
    const size_t at = header.size() + done * record;
    block.resize(k * record);
    f.seek(at);
    f.read_exactly(block.data(), block.size());
    nde::recolour_nde_points(block.data(), k, record, n, range);
    f.seek(at);
    f.write(block.data(), block.size());
  }
  f.close();
}

nlohmann::json clock_json(const nde::ClockOffset& c) {
  return {{"offset_s", c.offset_s},
          {"uncertainty_s", c.uncertainty_s},
          {"method", c.method},
          {"residual_jitter_s", c.residual_jitter_s}};
}

}  // namespace

FuseJob load_fuse_job(const std::optional<fs::path>& job_file,
                      const std::vector<Override>& overrides) {
  const JobTree tree = load_tree(job_file, overrides);
  const Value& root = tree.root;
  const schema::Context& ctx = tree.ctx;
  FuseJob job = decode_naming_file(job_file, [&] {
    FuseJob j;
    j.mesh = decode_mesh(root, ctx);
    const Value* f = root.find("fuse");
    if (!f) throw OptionError("fuse.poses", "is required (the pose log)");
    j = fuse_section_schema().decode(*f, "fuse", ctx);
    if (j.readings.has_value() == j.ascans.has_value())
      throw OptionError("fuse.readings", "give the readings or fuse.ascans (exactly one)");
    j.mesh = decode_mesh(root, ctx);
    j.toolpath = optional_toolpath(root, ctx);
    if (const Value* r = root.find("robot"))
      j.robot = robot_section_schema().decode(*r, "robot", ctx);
    return j;
  });
  if (job.robot) decode_naming_file(job_file, [&] { load_robot_model(*job.robot); });
  return job;
}

FuseSummary run_fuse(const FuseJob& job, const fs::path& out_dir, Progress* progress) {
  Timings timings(progress);
  Value options = Value::map();
  options.set("mesh", mesh_source_schema().encode(job.mesh));
  options.set("fuse", fuse_section_schema().encode(job));
  if (job.toolpath) options.set("toolpath", Value::text(job.toolpath->string()));
  if (job.robot) options.set("robot", robot_section_schema().encode(*job.robot));
  nlohmann::json report = {
      {"command", "fuse"}, {"software", software()}, {"options", to_json(options)}};

  timings.start("load");
  std::optional<Toolpath> toolpath;
  if (job.toolpath) {
    toolpath = io::read_toolpath(*job.toolpath);
    report["inputs"]["toolpath"] = describe_input(*job.toolpath);
  }
  Mesh mesh = read_part(job.mesh, report);
  compute_vertex_normals(mesh);
  // Readings held whole (streamed as one chunk): gated from A-scans (their
  // file is read whole), or parsed whole to estimate the clock offset;
  // otherwise scalar readings and the pose log stream a block at a time.
  std::optional<nde::Readings> held;
  std::optional<nde::AScans> scans;  // kept for scan.nde
  if (job.ascans) {
    scans = nde::parse_npy(io::read_text_file(job.ascans->data), job.ascans->data.string());
    const std::vector<double> times =
        nde::parse_ascan_times(io::read_text_file(job.ascans->times), job.ascans->times.string());
    if (times.size() != scans->count)
      throw FileError(job.ascans->times.string(), "holds " + std::to_string(times.size()) +
                                                      " time stamps for the " +
                                                      std::to_string(scans->count) +
                                                      " A-scans of " + job.ascans->data.string());
    held = nde::gate_features(*scans, times, job.ascans->setup);
    report["inputs"]["ascans"] = describe_input(job.ascans->data);
    report["inputs"]["ascan_times"] = describe_input(job.ascans->times);
  }
  const std::string pose_source = job.poses.string();
  // Each log is opened once: its header here, its rows streamed below.
  nde::PoseLogReader pose_reader(job.poses);
  std::optional<nde::ReadingsReader> reading_reader;
  if (job.readings) reading_reader.emplace(*job.readings);
  const bool is_joint_log = pose_reader.kind() == nde::PoseLogKind::joints;
  if (is_joint_log && !job.robot)
    throw FileError(pose_source, "is a joint log (t,j1..j6): the job needs a robot: section");
  // The logs' hashes are taken beside the fusion (they are its longest
  // files: a gigabyte hashes in about two seconds).
  auto pose_hash = std::async(std::launch::async, [&] { return describe_input(job.poses); });
  auto reading_hash = std::async(std::launch::async, [&] {
    return job.readings ? describe_input(*job.readings) : nlohmann::json();
  });
  timings.start("scene");
  const raycast::Scene scene(mesh);

  auto with_field = [](auto&& f) {
    try {
      return f();
    } catch (const OptionError& e) {
      throw e.within("fuse");
    }
  };
  timings.start("clock");
  // Estimating the offset needs both logs whole: they are read whole, and
  // streamed from memory after; a given offset streams them from the files.
  std::optional<nde::PoseLog> whole_poses;
  const bool by_waypoint = held ? held->is_by_waypoint : reading_reader->is_by_waypoint();
  const nde::ClockOffset clock = with_field([&] {
    if (job.fuse.clock_offset_s || by_waypoint) {
      nde::Readings none;
      none.is_by_waypoint = by_waypoint;
      return nde::clock_offset({}, none, nullptr, job.fuse);
    }
    const std::string text = io::read_text_file(job.poses);
    whole_poses = is_joint_log ? nde::poses_from_joints(nde::parse_joint_log(text, pose_source),
                                                        job.robot->robot, job.robot->cell)
                               : nde::parse_pose_log(text, pose_source);
    if (!held)
      held = nde::parse_readings(io::read_text_file(*job.readings), job.readings->string());
    return nde::clock_offset(*whole_poses, *held, toolpath ? &*toolpath : nullptr, job.fuse,
                             &scene);
  });

  FuseSummary s;
  write_outputs(out_dir, report, timings, [&](io::StagedOutput& out) {
    timings.start("fuse");
    nde::PoseLog pose_chunk;
    nde::JointLog joint_chunk;
    bool whole_given = false;
    const nde::PoseChunks poses = [&]() -> const nde::PoseLog* {
      if (whole_poses) return std::exchange(whole_given, true) ? nullptr : &*whole_poses;
      if (!is_joint_log) return pose_reader.next(pose_chunk) ? &pose_chunk : nullptr;
      if (!pose_reader.next(joint_chunk)) return nullptr;
      pose_chunk = nde::poses_from_joints(joint_chunk, job.robot->robot, job.robot->cell);
      return &pose_chunk;
    };
    nde::Readings reading_chunks[2];  // one placed while the next is read
    size_t which = 0;
    bool held_given = false;
    const nde::ReadingChunks readings = [&]() -> const nde::Readings* {
      if (held) return std::exchange(held_given, true) ? nullptr : &*held;
      nde::Readings& chunk = reading_chunks[which ^= 1];
      return reading_reader->next(chunk) ? &chunk : nullptr;
    };
    const std::vector<std::string> channels = held ? held->channels : reading_reader->channels();
    const bool is_array = job.fuse.array.has_value();
    const size_t record = nde::nde_points_record_bytes(channels.size(), is_array);

    // Each chunk of placed readings is drawn into the point files, onto the
    // mesh and into the C-scans. With no drift to take out and no readings
    // below the surface, that happens as they are placed (one pass) and the
    // points are coloured in place once the value range is known; otherwise
    // pass 1 spills them to a scratch file, the drift fit and the value
    // range see a fixed sample of them, and pass 2 draws them.
    bool has_depth = false;
    for (const std::string& c : channels) has_depth = has_depth || c.ends_with("_depth");
    const bool one_pass = job.fuse.detrend == nde::Detrend::none && !has_depth;
    nde::MeshValues on_mesh(mesh, job.footprint_m);
    std::optional<nde::CScanGrids> grids;
    if (toolpath) grids.emplace(*toolpath, nde::finest_cell(job.fuse), scans.has_value());
    const fs::path points_path = out.stage_path("nde_points.ply");
    const std::string points_name = (out_dir / "nde_points.ply").string();
    std::optional<BinaryFile> points, volume;
    std::optional<size_t> depth_channel;  // readings below the surface
    std::string body;
    auto draw = [&](const nde::NdeImage& chunk, const nde::ValueRange& range) {
      body.clear();
      nde::append_nde_points(body, chunk, job.normalization, range);
      points->write(body);
      if (volume) {
        body.clear();
        nde::append_nde_volume(body, chunk, *depth_channel, job.normalization, range);
        volume->write(body);
      }
      on_mesh.add(chunk);
      if (grids) grids->add(chunk);
    };
    if (one_pass) {
      points.emplace(points_path, points_name, "wb");
      points->write(nde::nde_points_ply_header(channels, 0, is_array, true));
    }

    std::optional<BinaryFile> spill;
    const fs::path spill_path = out.scratch_path("nde_points.bin");
    if (!one_pass) spill.emplace(spill_path, spill_path.string(), "wb");
    nde::DetrendFit drift(job.fuse.detrend, job.fuse.detrend_degree);
    constexpr size_t kRangeSample = size_t{1} << 18;
    std::vector<nde::NdePoint> sample;
    size_t sampled = 0, imaged = 0;
    const nde::NdeImage counts = with_field([&] {
      return nde::fuse_stream(mesh, scene, poses, readings, toolpath ? &*toolpath : nullptr,
                              job.fuse, clock, [&](nde::NdeImage&& chunk) {
                                const std::uint64_t n = chunk.points.size();
                                if (spill) {
                                  spill->write(&n, sizeof n);
                                  spill->write(chunk.points.data(), n * sizeof(nde::NdePoint));
                                  spill->write(chunk.channel_values.data(),
                                               chunk.channel_values.size() * sizeof(double));
                                } else {
                                  draw(chunk, {0.0, 1.0});  // coloured below
                                }
                                for (const nde::NdePoint& p : chunk.points) {
                                  drift.add(p);
                                  const size_t slot = nde::reservoir_slot(sampled++, kRangeSample);
                                  if (slot == sample.size())
                                    sample.push_back(p);
                                  else if (slot < kRangeSample)
                                    sample[slot] = p;
                                }
                                imaged += n;
                              });
    });
    if (spill) spill->close();
    drift.fit();
    std::vector<double> values;
    for (const nde::NdePoint& p : sample) values.push_back(p.value - drift.drift(p));
    const nde::ValueRange range = nde::value_range(job.normalization, values);

    timings.start("image");
    size_t below = 0;  // nde_volume.ply's points
    if (one_pass) {
      points->close();
      colour_points_file(points_path, points_name,
                         nde::nde_points_ply_header(channels, imaged, is_array, true), imaged,
                         record, job.normalization, range);
    } else {
      // The imaged depth channel, or the first one.
      for (size_t c = 0; c < channels.size(); ++c)
        if (channels[c].ends_with("_depth") && (!depth_channel || c == counts.value_channel))
          depth_channel = c;
      auto for_each_chunk = [&](const std::function<void(nde::NdeImage&)>& f) {
        BinaryFile in(spill_path, spill_path.string(), "rb");
        nde::NdeImage chunk;
        chunk.channels = channels;
        chunk.value_channel = counts.value_channel;
        chunk.is_array = is_array;
        for (std::uint64_t n = 0; in.read(&n, sizeof n);) {
          chunk.points.resize(n);
          chunk.channel_values.resize(n * channels.size());
          in.read_exactly(chunk.points.data(), n * sizeof(nde::NdePoint));
          in.read_exactly(chunk.channel_values.data(),
                          chunk.channel_values.size() * sizeof(double));
          for (nde::NdePoint& p : chunk.points) p.value -= drift.drift(p);
          f(chunk);
        }
      };
      if (depth_channel)
        for_each_chunk(
            [&](nde::NdeImage& chunk) { below += nde::nde_volume_count(chunk, *depth_channel); });
      points.emplace(points_path, points_name, "wb");
      points->write(nde::nde_points_ply_header(channels, imaged, is_array));
      if (depth_channel) {
        volume.emplace(out.stage_path("nde_volume.ply"), (out_dir / "nde_volume.ply").string(),
                       "wb");
        volume->write(nde::nde_volume_ply_header(channels[*depth_channel], below));
      }
      for_each_chunk([&](nde::NdeImage& chunk) { draw(chunk, range); });
      points->close();
      if (volume) volume->close();
    }
    s.files.push_back("nde_points.ply");
    const std::vector<double> mesh_values = on_mesh.values();
    const std::vector<nde::CScan> cscans = grids ? grids->cscans() : std::vector<nde::CScan>{};

    s.readings_in = counts.readings_in;
    s.imaged = imaged;
    s.set_aside = counts.set_aside_total();
    NDE5D_ASSERT(s.imaged + s.set_aside == s.readings_in);
    s.clock = counts.clock;
    s.range = range;
    s.cscans = cscans.size();
    nlohmann::json set_aside = nlohmann::json::object();
    for (const auto& [reason, count] : counts.set_aside) {
      set_aside[std::string(nde::to_string(reason))] = count;
      if (count) s.set_aside_by_reason[std::string(nde::to_string(reason))] = count;
    }
    size_t with_data = 0;
    for (double v : mesh_values) with_data += std::isfinite(v) ? 1 : 0;
    nlohmann::json nde_report = {
        {"readings_in", counts.readings_in},
        {"imaged", imaged},
        {"set_aside", set_aside},
        {"clock_offset_s", counts.clock.offset_s},
        {"clock_offset_uncertainty_s", counts.clock.uncertainty_s},
        {"clock", clock_json(counts.clock)},
        {"value", channels[counts.value_channel]},
        {"channels", channels},
        {"value_range", {{"low", range.low}, {"high", range.high}}},
        {"value_range_from",
         sampled <= kRangeSample
             ? "every imaged reading"
             : "a fixed sample of " + std::to_string(kRangeSample) + " imaged readings"},
        {"normalization", to_json(nde::normalization_schema().encode(job.normalization))},
        {"pose_rows", counts.pose_rows},
        {"repeated_pose_rows_dropped", counts.repeated_pose_rows},
        {"mesh_vertices", mesh.vertices.size()},
        {"mesh_vertices_with_data", with_data},
        {"footprint_m", job.footprint_m}};
    nlohmann::json cscan_report = nlohmann::json::array();
    auto cscan_name = [&](const nde::CScan& c, const char* ext) {
      return cscans.size() == 1 ? std::string("cscan.") + ext
                                : "cscan_" + std::to_string(c.segment) + "." + ext;
    };
    for (const nde::CScan& c : cscans)
      cscan_report.push_back({{"segment", c.segment},
                              {"png", cscan_name(c, "png")},
                              {"npy", cscan_name(c, "npy")},
                              {"rows", c.rows},
                              {"cols", c.cols},
                              {"u0_m", c.u0},
                              {"v0_m", c.v0},
                              {"du_m", c.du},
                              {"dv_m", c.dv}});
    nde_report["cscans"] = cscan_report;
    if (depth_channel)
      nde_report["volume"] = {{"file", "nde_volume.ply"},
                              {"depth_channel", channels[*depth_channel]},
                              {"points", below}};
    // A-scans go into scan.nde, one per C-scan cell, while they fit in 1 GiB.
    size_t cube_values = 0;
    for (const nde::CScan& c : cscans) cube_values += c.cells.size() * (scans ? scans->samples : 0);
    const bool with_ascans = scans && cube_values <= (size_t{1} << 28);
    if (!cscans.empty()) {
      nde_report["nde_file"] = {
          {"file", "scan.nde"}, {"format_version", "4.4.0"}, {"groups", cscans.size()}};
      if (scans)
        nde_report["nde_file"]["ascans"] =
            with_ascans ? nlohmann::json("one per C-scan cell: the reading nearest its centre")
                        : nlohmann::json("left out: " + std::to_string(cube_values) +
                                         " samples on the C-scan grids exceed 2^28 (1 GiB)");
    }
    if (job.fuse.array)
      nde_report["array"] = {{"elements", job.fuse.array->elements.size()},
                             {"subtract_mean", job.fuse.array->subtract_mean},
                             {"readings_are", "element samples (reading rows x elements)"}};
    if (!toolpath) nde_report["cscans_skipped"] = "no toolpath: the C-scan needs its segments";
    report["nde"] = nde_report;
    if (imaged == 0)
      report["warnings"].push_back(
          "no reading was imaged: every one was set aside (nde.set_aside says why)");
    report["inputs"]["poses"] = pose_hash.get();
    if (job.readings) report["inputs"]["readings"] = reading_hash.get();

    out.stage("nde_mesh.ply", nde::nde_mesh_ply(mesh, mesh_values, job.normalization, range));
    s.files.push_back("nde_mesh.ply");
    for (const nde::CScan& c : cscans) {
      out.stage(cscan_name(c, "png"), nde::cscan_png(c, job.normalization, range));
      out.stage(cscan_name(c, "npy"), nde::cscan_npy(c));
      s.files.push_back(cscan_name(c, "png"));
      s.files.push_back(cscan_name(c, "npy"));
    }
    if (depth_channel) s.files.push_back("nde_volume.ply");
    if (!cscans.empty()) {
      // A gate's amplitude is in % of full-screen height, as .nde's C-scans are.
      const bool is_percent =
          job.ascans.has_value() && channels[counts.value_channel].ends_with("_amp");
      nde::NdeFileAScans a;
      if (with_ascans) a = {&*scans, job.ascans->setup.sample_rate_hz, job.ascans->setup.delay_s};
      out.stage("scan.nde", nde::nde_file(cscans, range, is_percent, a));
      s.files.push_back("scan.nde");
    }
  });
  s.files.push_back("report.json");
  return s;
}

SimulateJob load_simulate_job(const std::optional<fs::path>& job_file,
                              const std::vector<Override>& overrides) {
  const JobTree tree = load_tree(job_file, overrides);
  const Value& root = tree.root;
  const schema::Context& ctx = tree.ctx;
  SimulateJob job = decode_naming_file(job_file, [&] {
    SimulateJob j;
    j.mesh = decode_mesh(root, ctx);
    j.toolpath = decode_toolpath(root, ctx);
    if (const Value* s = root.find("simulate"))
      j.options = simulate_section_schema().decode(*s, "simulate", ctx);
    if (const Value* r = root.find("robot"))
      j.robot = robot_section_schema().decode(*r, "robot", ctx);
    return j;
  });
  if (job.robot) decode_naming_file(job_file, [&] { load_robot_model(*job.robot); });
  return job;
}

SimulateSummary run_simulate(const SimulateJob& job, const fs::path& out_dir, Progress* progress) {
  Timings timings(progress);
  Value options = Value::map();
  options.set("mesh", mesh_source_schema().encode(job.mesh));
  options.set("toolpath", Value::text(job.toolpath.string()));
  options.set("simulate", simulate_section_schema().encode(job.options));
  if (job.robot) options.set("robot", robot_section_schema().encode(*job.robot));
  nlohmann::json report = {
      {"command", "simulate"}, {"software", software()}, {"options", to_json(options)}};
  timings.start("load");
  const Toolpath path = io::read_toolpath(job.toolpath);
  report["inputs"]["toolpath"] = describe_input(job.toolpath);
  const Mesh mesh = read_part(job.mesh, report);
  timings.start("scene");
  const raycast::Scene scene(mesh);
  // With a robot the arm times every move, as `nde5d solve` does (rows at
  // the simulator's scan speed); a move with an unreachable end keeps the
  // TCP speeds.
  std::vector<double> move_times;
  size_t timed = 0;
  if (job.robot) {
    timings.start("kinematics");
    kin::TimingOptions timing = job.robot->timing;
    timing.scan_speed_mps = job.options.scan_speed_mps;
    move_times = kin::move_times_s(
        job.robot->robot, path,
        kin::solve_path(job.robot->robot, job.robot->cell, path, job.robot->solve), timing);
    for (size_t k = 1; k < move_times.size(); ++k) timed += std::isfinite(move_times[k]) ? 1 : 0;
  }
  timings.start("simulate");
  const nde::SimulatedScan scan = [&] {
    try {
      return nde::simulate(mesh, scene, path, job.options, move_times);
    } catch (const OptionError& e) {
      throw e.within("simulate");
    }
  }();
  nlohmann::json truth = {{"clock_offset_s", job.options.clock_offset_s},
                          {"duration_s", scan.duration_s},
                          {"channels", scan.readings.channels}};
  truth["defects"] = nlohmann::json::array();
  for (const nde::SimulatedDefect& d : scan.defects) {
    const Eigen::Vector3d below = d.surface_point - d.defect.depth_m * d.normal;
    truth["defects"].push_back(
        {{"type", std::string(enum_name(d.defect.kind))},
         {"surface_point_m", {d.surface_point.x(), d.surface_point.y(), d.surface_point.z()}},
         {"normal", {d.normal.x(), d.normal.y(), d.normal.z()}},
         {"point_m", {below.x(), below.y(), below.z()}},
         {"snapped_m", d.snapped_m},
         {"diameter_m", d.defect.diameter_m},
         {"width_m", d.defect.width_m},
         {"depth_m", d.defect.depth_m},
         {"length_m", d.defect.length_m}});
  }
  SimulateSummary s{
      scan.poses.t_s.size(), scan.readings.size(), scan.defects.size(), scan.duration_s, {}};
  report["simulate"] = {
      {"poses", s.poses},
      {"readings", s.readings},
      {"dropped_readings",
       static_cast<size_t>(std::floor(scan.duration_s * job.options.reading_rate_hz)) + 1 -
           s.readings},
      {"duration_s", scan.duration_s},
      {"defects", s.defects}};
  report["simulate"]["timing"] =
      job.robot ? nlohmann::json{{"model", "kinematic"},
                                 {"robot", job.robot->model},
                                 {"moves_timed", timed},
                                 {"moves_at_tcp_speed", path.waypoints.size() - 1 - timed}}
                : nlohmann::json{{"model", "tcp_speed"}};
  write_outputs(out_dir, report, timings, [&](io::StagedOutput& out) {
    out.stage("poses.csv", nde::pose_log_csv(scan.poses));
    out.stage("readings.csv", nde::readings_csv(scan.readings));
    out.stage("truth.json", truth.dump(2) + "\n");
    if (job.options.ascans) {
      const auto samples = static_cast<size_t>(job.options.ascans->samples);
      out.stage("ascans.npy", nde::npy_bytes(scan.ascans, scan.readings.size(), samples, true));
      std::string times = "t\n";
      for (double t : scan.readings.t_s) {
        char b[32];
        const auto r = std::to_chars(b, b + sizeof b, t);
        times.append(b, r.ptr).append("\n");
      }
      out.stage("ascan_t.csv", times);
    }
  });
  s.files = {"poses.csv", "readings.csv", "truth.json", "report.json"};
  if (job.options.ascans) s.files.insert(s.files.begin() + 2, {"ascans.npy", "ascan_t.csv"});
  return s;
}

}  // namespace nde5d::pipeline
