#include "forage/worker/reports/trial_summary.h"

#include <cmath>
#include <cstdio>

#include "forage/common/decimal.h"
#include "forage/proto/json_document.h"
#include "forage/proto/reports.pb.h"

namespace forage::worker {

Stat Summarize(const std::vector<double>& values) {
  Stat s;
  double sum = 0.0;
  for (double v : values) {
    if (std::isfinite(v)) {
      sum += v;
      ++s.n;
    }
  }
  if (s.n == 0) {
    s.mean = s.sd = NAN;
    return s;
  }
  s.mean = sum / s.n;
  if (s.n < 2) return s;
  double sq = 0.0;
  for (double v : values) {
    if (std::isfinite(v)) sq += (v - s.mean) * (v - s.mean);
  }
  s.sd = std::sqrt(sq / (s.n - 1));
  return s;
}

const char* FigureName(Figure f) {
  switch (f) {
    case Figure::kDeliveries:
      return "deliveries";
    case Figure::kPickups:
      return "pickups";
    case Figure::kForagingRate:
      return "foraging_rate";
    case Figure::kCollisionPerRobotPerTarget:
      return "collision_per_robot_per_target_s";
    case Figure::kTravelPerRobotPerTarget:
      return "travel_per_robot_per_target_s";
    case Figure::kSearchPerRobotPerTarget:
      return "search_per_robot_per_target_s";
    case Figure::kCollisionSeconds:
      return "collision_s";
    case Figure::kTravelSeconds:
      return "travel_s";
    case Figure::kSearchSeconds:
      return "search_s";
    case Figure::kCount:
      break;
  }
  return "?";
}

double FigureValue(const sim::TrialMetrics& m, Figure f) {
  switch (f) {
    case Figure::kDeliveries:
      return m.deliveries;
    case Figure::kPickups:
      return m.pickups;
    case Figure::kForagingRate:
      return m.ForagingRate();
    case Figure::kCollisionPerRobotPerTarget:
      return m.CollisionPerRobotPerTarget();
    case Figure::kTravelPerRobotPerTarget:
      return m.TravelPerRobotPerTarget();
    case Figure::kSearchPerRobotPerTarget:
      return m.SearchPerRobotPerTarget();
    case Figure::kCollisionSeconds:
      return m.collision_seconds;
    case Figure::kTravelSeconds:
      return m.travel_seconds;
    case Figure::kSearchSeconds:
      return m.search_seconds;
    case Figure::kCount:
      break;
  }
  return NAN;
}

namespace {

constexpr int kFigureCount = static_cast<int>(Figure::kCount);

}  // namespace

Stat FigureStat(const RunReport& report, Figure f) {
  std::vector<double> values;
  values.reserve(report.trials.size());
  for (const sim::TrialMetrics& m : report.trials) values.push_back(FigureValue(m, f));
  return Summarize(values);
}

namespace {

void Appendf(std::string& out, const char* format, double a, double b = 0.0) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, a, b);
  out += buf;
}

}  // namespace

std::string FormatReportText(const RunReport& report) {
  // The setting that ran, so that a re-run on another setting shows at once.
  const pb::ExperimentConfig& setting = report.setting;
  const size_t n = report.trials.size();
  std::string out =
      report.config_name + " (" + report.algorithm + ", " + std::to_string(setting.robots()) +
      " robots, " + std::to_string(setting.targets()) + " targets, " +
      common::ShortestDecimal(setting.length_seconds()) + " s), " + std::to_string(n) +
      (n == 1 ? " trial" : " trials") + ", seed " + std::to_string(report.seed) + "\n";
  out +=
      "trial  deliveries  pickups  rate/robot/min  collision/r/t s  travel/r/t s  search/r/t s\n";
  for (size_t i = 0; i < report.trials.size(); ++i) {
    const sim::TrialMetrics& m = report.trials[i];
    char buf[160];
    std::snprintf(buf, sizeof buf, "%5zu  %10d  %7d  %14.4f  %15.3f  %12.3f  %12.3f\n", i,
                  m.deliveries, m.pickups, m.ForagingRate(), m.CollisionPerRobotPerTarget(),
                  m.TravelPerRobotPerTarget(), m.SearchPerRobotPerTarget());
    out += buf;
  }
  // One trial has no sd (the JSON leaves it out too): the mean alone.
  out += report.trials.size() >= 2 ? "mean ± sd over trials:\n" : "mean of the one trial:\n";
  for (int f = 0; f < kFigureCount; ++f) {
    const Stat s = FigureStat(report, static_cast<Figure>(f));
    char name[48];
    std::snprintf(name, sizeof name, "  %-34s", FigureName(static_cast<Figure>(f)));
    out += name;
    if (s.n >= 2) {
      Appendf(out, "%12.4f ± %.4f", s.mean, s.sd);
    } else {
      Appendf(out, "%12.4f", s.mean);
    }
    if (s.n != static_cast<int>(report.trials.size())) out += "  (n = " + std::to_string(s.n) + ")";
    out += '\n';
  }
  return out;
}

void ToProto(const Stat& stat, pb::FigureSummary* out) {
  out->Clear();
  out->set_n(stat.n);
  if (stat.n >= 1) out->set_mean(stat.mean);
  if (stat.n >= 2) out->set_sd(stat.sd);
}

namespace {

// Sets a TrialReport field by the figure's name (the names are the same).
void SetFigure(pb::TrialReport* trial, Figure f, double value) {
  if (!std::isfinite(value)) return;  // undefined: left out
  const google::protobuf::FieldDescriptor* field =
      trial->GetDescriptor()->FindFieldByName(FigureName(f));
  const google::protobuf::Reflection* reflection = trial->GetReflection();
  if (field->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_INT32) {
    reflection->SetInt32(trial, field, static_cast<int32_t>(value));
  } else {
    reflection->SetDouble(trial, field, value);
  }
}

}  // namespace

pb::ExperimentConfig SettingAsRun(const pb::ExperimentConfig& config, int64_t trials,
                                  uint64_t seed) {
  pb::ExperimentConfig out = config;
  out.set_trials(static_cast<int32_t>(trials));
  out.set_seed(seed);
  out.clear_genome();
  return out;
}

std::string AlgorithmName(const sim::TrialConfig& trial) {
  return trial.algorithm == sim::Algorithm::kCpfa ? "CPFA" : "MPFA";
}

std::string FormatReportJson(const RunReport& report) {
  pb::SimRunReport out;
  out.set_schema(proto::kSimRunSchema);
  out.set_build_id(report.build_id);
  out.set_config(report.config_name);
  out.set_algorithm(report.algorithm);
  out.set_seed(report.seed);
  *out.mutable_setting() = proto::WithDefaultsFilled(report.setting);
  *out.mutable_genome() = report.genome;
  for (size_t i = 0; i < report.trials.size(); ++i) {
    const sim::TrialMetrics& m = report.trials[i];
    pb::TrialReport* trial = out.add_trials();
    trial->set_trial(static_cast<int32_t>(i));
    if (i < report.trial_seeds.size()) trial->set_seed(report.trial_seeds[i]);
    for (int f = 0; f < kFigureCount; ++f) {
      SetFigure(trial, static_cast<Figure>(f), FigureValue(m, static_cast<Figure>(f)));
    }
    for (int32_t d : m.deliveries_per_nest) trial->add_deliveries_per_nest(d);
    for (int32_t d : m.deliveries_per_minute) trial->add_deliveries_per_minute(d);
    for (const sim::RobotMetrics& r : m.robots) {
      pb::RobotReport* robot = trial->add_robots();
      robot->set_deliveries(r.deliveries);
      robot->set_pickups(r.pickups);
      robot->set_collision_s(r.collision_seconds);
      robot->set_travel_s(r.travel_seconds);
      robot->set_search_s(r.search_seconds);
    }
  }
  for (int f = 0; f < kFigureCount; ++f) {
    const Figure figure = static_cast<Figure>(f);
    pb::Summary* summary = out.mutable_summary();
    const google::protobuf::FieldDescriptor* field =
        summary->GetDescriptor()->FindFieldByName(FigureName(figure));
    ToProto(
        FigureStat(report, figure),
        static_cast<pb::FigureSummary*>(summary->GetReflection()->MutableMessage(summary, field)));
  }
  return proto::ToJsonDocument(out);
}

}  // namespace forage::worker
