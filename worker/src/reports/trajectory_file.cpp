#include "forage/worker/reports/trajectory_file.h"

#include <zip.h>

#include <memory>

namespace forage::worker {

namespace {

template <typename T>
NamedArray Array(const std::string& name, const char* dtype, const std::vector<T>& values,
                 std::vector<int64_t> shape) {
  if (values.empty()) return {name, dtype, std::move(shape), {}};
  const char* begin = reinterpret_cast<const char*>(values.data());
  return {name, dtype, std::move(shape), {begin, begin + values.size() * sizeof(T)}};
}

template <typename T>
NamedArray Scalar(const std::string& name, const char* dtype, T value) {
  return Array(name, dtype, std::vector<T>{value}, {});
}

NamedArray Points(const std::string& name, const std::vector<sim::Point>& points) {
  std::vector<double> xy;
  for (const sim::Point& p : points) {
    xy.push_back(p.x);
    xy.push_back(p.y);
  }
  return Array(name, "<f8", xy, {static_cast<int64_t>(points.size()), 2});
}

// A 0-d numpy string ('<U'): UTF-32, little-endian; `text` is ASCII.
NamedArray Text(const std::string& name, const std::string& text) {
  std::vector<uint32_t> chars(text.begin(), text.end());
  NamedArray a = Array(name, "", chars, {});
  a.dtype = "<U" + std::to_string(text.size());
  return a;
}

std::string ShapeText(const std::vector<int64_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) s += (i > 0 ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

}  // namespace

std::vector<NamedArray> TrajectoryArrays(const sim::Trajectory& t) {
  const int64_t frames = t.frame_count(), robots = t.robots;
  const int64_t nests = static_cast<int64_t>(t.nests.size());
  std::vector<double> seconds;
  for (int64_t tick : t.frame_ticks) seconds.push_back(static_cast<double>(tick) * t.tick_seconds);
  const auto waypoints = static_cast<int64_t>(t.waypoint_x.size());
  std::vector<int64_t> tick;
  std::vector<int32_t> robot, target, nest;
  std::vector<uint8_t> kind;
  std::vector<double> x, y;
  for (const sim::TrajectoryEvent& e : t.events) {
    tick.push_back(e.tick);
    robot.push_back(e.robot);
    kind.push_back(static_cast<uint8_t>(e.kind));
    target.push_back(e.target);
    nest.push_back(e.nest);
    x.push_back(e.position.x);
    y.push_back(e.position.y);
  }
  const auto events = static_cast<int64_t>(t.events.size());
  return {
      Scalar("robots", "<i4", t.robots),
      Scalar("tick_seconds", "<f8", t.tick_seconds),
      Scalar("total_ticks", "<i8", t.total_ticks),
      Scalar("arena_size", "<f8", t.arena_size),
      Points("nests", t.nests),
      Scalar("nest_radius", "<f8", t.nest_radius),
      Points("targets", t.targets),
      Array("target_taken_tick", "<i8", t.target_taken_tick,
            {static_cast<int64_t>(t.target_taken_tick.size())}),
      Array("tick", "<i8", t.frame_ticks, {frames}),
      Array("time", "<f8", seconds, {frames}),
      Array("x", "<f8", t.x, {frames, robots}),
      Array("y", "<f8", t.y, {frames, robots}),
      Array("heading", "<f8", t.heading, {frames, robots}),
      Array("state", "|u1", t.mode, {frames, robots}),
      Array("carrying", "|b1", t.carrying, {frames, robots}),
      Array("avoiding", "|b1", t.avoiding, {frames, robots}),
      Array("informed", "|b1", t.informed, {frames, robots}),
      Array("targets_left", "<i4", t.targets_left, {frames}),
      Array("deliveries_per_nest", "<i4", t.nest_deliveries, {frames, nests}),
      Array("waypoint_begin", "<i8", t.waypoint_begin, {frames + 1}),
      Array("waypoint_x", "<f8", t.waypoint_x, {waypoints}),
      Array("waypoint_y", "<f8", t.waypoint_y, {waypoints}),
      Array("waypoint_strength", "<f8", t.waypoint_strength, {waypoints}),
      Array("waypoint_nest", "<i4", t.waypoint_nest, {waypoints}),
      Array("event_tick", "<i8", tick, {events}),
      Array("event_robot", "<i4", robot, {events}),
      Array("event_kind", "|u1", kind, {events}),
      Array("event_target", "<i4", target, {events}),
      Array("event_nest", "<i4", nest, {events}),
      Array("event_x", "<f8", x, {events}),
      Array("event_y", "<f8", y, {events}),
      Scalar("deliveries", "<i4", t.metrics.deliveries),
      Scalar("pickups", "<i4", t.metrics.pickups),
  };
}

std::vector<NamedArray> SourceArrays(const TrajectorySource& source) {
  std::vector<double> genes(sim::kGenomeSize);
  sim::GenomeToArray(source.genome, genes.data());
  return {
      Scalar("seed", "<u8", source.seed),
      Scalar("trial", "<i4", source.trial),
      Scalar("trial_seed", "<u8", source.trial_seed),
      Array("genome", "<f8", genes, {sim::kGenomeSize}),
      Scalar("fitness", "<i4", source.fitness),
  };
}

std::string NpyBytes(const NamedArray& array) {
  std::string header = "{'descr': '" + array.dtype +
                       "', 'fortran_order': False, 'shape': " + ShapeText(array.shape) + ", }";
  // Magic (6) + version (2) + length (2) + header + '\n' is a multiple of 64.
  const size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  out.append(array.bytes.begin(), array.bytes.end());
  return out;
}

bool WriteNpz(const std::string& path, const std::vector<NamedArray>& arrays, std::string* error) {
  int code = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  if (archive == nullptr) {
    zip_error_t why;
    zip_error_init_with_code(&why, code);
    *error = "cannot write " + path + ": " + zip_error_strerror(&why);
    zip_error_fini(&why);
    return false;
  }
  // libzip reads each buffer at zip_close(), so the .npy bytes live until then.
  std::vector<std::string> files;
  files.reserve(arrays.size() + 1);
  std::vector<NamedArray> all = {Text("schema", kTrajectorySchema)};
  all.insert(all.end(), arrays.begin(), arrays.end());
  for (const NamedArray& a : all) {
    files.push_back(NpyBytes(a));
    zip_source_t* source = zip_source_buffer(archive, files.back().data(), files.back().size(), 0);
    const zip_int64_t index = source == nullptr ? -1
                                                : zip_file_add(archive, (a.name + ".npy").c_str(),
                                                               source, ZIP_FL_ENC_UTF_8);
    if (index < 0) {
      if (source != nullptr) zip_source_free(source);
      *error = "cannot write " + path + ": " + zip_strerror(archive);
      zip_discard(archive);
      return false;
    }
    zip_set_file_compression(archive, static_cast<zip_uint64_t>(index), ZIP_CM_DEFLATE, 6);
  }
  if (zip_close(archive) != 0) {
    *error = "cannot write " + path + ": " + zip_strerror(archive);
    zip_discard(archive);
    return false;
  }
  return true;
}

}  // namespace forage::worker
