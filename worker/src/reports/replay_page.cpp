#include "forage/worker/reports/replay_page.h"

#include <google/protobuf/stubs/strutil.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "forage/common/json_writer.h"
#include "forage/sim_core/genes.h"

namespace forage::worker {

namespace {

#include "replay_template.inc"

constexpr char kDataMarker[] = "/*FORAGE_REPLAY_DATA*/";
constexpr double kPositionSteps = 60000.0;  // quanta across the arena's side
constexpr double kHeadingScale = 10000.0;   // quanta per radian

template <typename T>
std::string Base64(const std::vector<T>& values) {
  std::string out;
  const char* bytes = reinterpret_cast<const char*>(values.data());
  google::protobuf::Base64Escape(google::protobuf::StringPiece(bytes, values.size() * sizeof(T)),
                                 &out);
  return json::String(out);
}

int16_t Quantise(double value, double quantum) {
  return static_cast<int16_t>(std::clamp(std::lround(value / quantum), -32767L, 32767L));
}

void AddSetting(const sim::Trajectory& t, const ReplayInfo& info, json::Object& json) {
  json.Text("title", info.title);
  json.Text("config", info.config_text);
  json.Text("build_id", info.build_id);
  json.Text("algorithm", info.algorithm);
  json.Text("profile", info.profile);
  // 64-bit seeds as text: a JavaScript number holds 53 bits.
  json.Text("seed", std::to_string(info.seed));
  json.Number("trial", info.trial);
  json.Text("trial_seed", std::to_string(info.trial_seed));
  json.Number("fitness", info.fitness);
  json.Text("fitness_noun", info.fitness_noun);
  json.Number("frame_seconds", info.frame_seconds);
  std::string genes = "[";
  std::vector<double> values(sim::kGenomeSize);
  sim::GenomeToArray(info.genome, values.data());
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    genes +=
        std::string(i > 0 ? "," : "") +
        json::Object().Text("name", sim::kGenes[i].name).Text("unit", sim::kGenes[i].unit).Close();
  }
  json.Raw("genes", genes + "]");
  json.Raw("genome", json::Numbers(values));
  json.Number("robots", t.robots);
  json.Number("robot_radius", info.robot_radius);
  json.Number("target_count", static_cast<double>(t.targets.size()));
  json.Number("arena_size", t.arena_size);
  json.Number("tick_seconds", t.tick_seconds);
  json.Number("total_ticks", static_cast<double>(t.total_ticks));
  std::string nests = "[";
  for (size_t k = 0; k < t.nests.size(); ++k) {
    nests += (k > 0 ? "," : "") + json::Numbers({t.nests[k].x, t.nests[k].y});
  }
  json.Raw("nests", nests + "]");
  json.Number("nest_radius", t.nest_radius);
  json.Number("deliveries", t.metrics.deliveries);
  json.Raw("deliveries_per_nest", json::Integers({t.metrics.deliveries_per_nest.begin(),
                                                  t.metrics.deliveries_per_nest.end()}));
}

void AddFrames(const sim::Trajectory& t, double quantum, json::Object& json) {
  std::vector<int32_t> ticks(t.frame_ticks.begin(), t.frame_ticks.end());
  std::vector<int16_t> x, y, heading, targets;
  std::vector<uint8_t> flags;
  for (size_t i = 0; i < t.x.size(); ++i) {
    x.push_back(Quantise(t.x[i], quantum));
    y.push_back(Quantise(t.y[i], quantum));
    heading.push_back(Quantise(t.heading[i], 1.0 / kHeadingScale));
    // Bits 0-1 the mode, 2 carrying, 3 avoiding, 4 informed.
    flags.push_back(static_cast<uint8_t>(t.mode[i] | t.carrying[i] << 2 | t.avoiding[i] << 3 |
                                         t.informed[i] << 4));
  }
  for (const sim::Point& p : t.targets) {
    targets.push_back(Quantise(p.x, quantum));
    targets.push_back(Quantise(p.y, quantum));
  }
  std::vector<int32_t> taken(t.target_taken_tick.begin(), t.target_taken_tick.end());
  json.Number("quantum", quantum);
  json.Raw("frame_ticks", Base64(ticks));
  json.Raw("x", Base64(x));
  json.Raw("y", Base64(y));
  json.Raw("heading", Base64(heading));
  json.Raw("flags", Base64(flags));
  json.Raw("targets", Base64(targets));
  json.Raw("target_taken_tick", Base64(taken));
}

void AddWaypoints(const sim::Trajectory& t, double quantum, json::Object& json) {
  std::vector<int32_t> begin(t.waypoint_begin.begin(), t.waypoint_begin.end());
  std::vector<int16_t> x, y;
  std::vector<uint8_t> strength, nest;
  for (size_t w = 0; w < t.waypoint_x.size(); ++w) {
    x.push_back(Quantise(t.waypoint_x[w], quantum));
    y.push_back(Quantise(t.waypoint_y[w], quantum));
    strength.push_back(
        static_cast<uint8_t>(std::lround(std::clamp(t.waypoint_strength[w], 0.0, 1.0) * 255)));
    nest.push_back(static_cast<uint8_t>(t.waypoint_nest[w]));
  }
  json.Raw("waypoint_begin", Base64(begin));
  json.Raw("waypoint_x", Base64(x));
  json.Raw("waypoint_y", Base64(y));
  json.Raw("waypoint_strength", Base64(strength));
  json.Raw("waypoint_nest", Base64(nest));
}

void AddEvents(const sim::Trajectory& t, json::Object& json) {
  std::vector<int64_t> tick, robot, kind, target, nest;
  for (const sim::TrajectoryEvent& e : t.events) {
    tick.push_back(e.tick);
    robot.push_back(e.robot);
    kind.push_back(static_cast<int32_t>(e.kind));
    target.push_back(e.target);
    nest.push_back(e.nest);
  }
  json.Raw("events", json::Object()
                         .Raw("tick", json::Integers(tick))
                         .Raw("robot", json::Integers(robot))
                         .Raw("kind", json::Integers(kind))
                         .Raw("target", json::Integers(target))
                         .Raw("nest", json::Integers(nest))
                         .Close());
}

}  // namespace

bool ReplayHtml(const sim::Trajectory& trajectory, const ReplayInfo& info, std::string* html,
                std::string* error) {
  constexpr auto kInt32Max = static_cast<size_t>(std::numeric_limits<int32_t>::max());
  if (trajectory.waypoint_x.size() > kInt32Max || trajectory.nests.size() > 255 ||
      trajectory.total_ticks > std::numeric_limits<int32_t>::max()) {
    *error =
        "the trial is too large to replay (over 2^31 ticks or waypoint entries, or over "
        "255 nests): record fewer frames (--every)";
    return false;
  }
  const double quantum = trajectory.arena_size / kPositionSteps;
  json::Object json;
  AddSetting(trajectory, info, json);
  AddFrames(trajectory, quantum, json);
  AddWaypoints(trajectory, quantum, json);
  AddEvents(trajectory, json);
  const std::string page = kReplayTemplate;
  const size_t at = page.find(kDataMarker);
  *html = page.substr(0, at) + json.Close() + page.substr(at + sizeof kDataMarker - 1);
  return true;
}

}  // namespace forage::worker
