#include "forage/worker/trial_summary.h"

#include <cmath>
#include <cstdio>

#include "forage/proto/json_writer.h"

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

Stat FigureStat(const RunReport& report, Figure f) {
  std::vector<double> values;
  values.reserve(report.trials.size());
  for (const sim::TrialMetrics& m : report.trials) values.push_back(FigureValue(m, f));
  return Summarize(values);
}

void Appendf(std::string& out, const char* format, double a, double b = 0.0) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, a, b);
  out += buf;
}

}  // namespace

std::string FormatReportText(const RunReport& report) {
  std::string out = report.config_name + " (" + report.algorithm + "), " +
                    std::to_string(report.trials.size()) + " trials, seed " +
                    std::to_string(report.seed) + "\n";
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
  out += "mean ± sd over trials:\n";
  for (int f = 0; f < kFigureCount; ++f) {
    const Stat s = FigureStat(report, static_cast<Figure>(f));
    char name[48];
    std::snprintf(name, sizeof name, "  %-34s", FigureName(static_cast<Figure>(f)));
    out += name;
    Appendf(out, "%12.4f ± %.4f", s.mean, s.sd);
    if (s.n != static_cast<int>(report.trials.size())) out += "  (n = " + std::to_string(s.n) + ")";
    out += '\n';
  }
  return out;
}

std::string FormatReportJson(const RunReport& report) {
  proto::JsonWriter w;
  w.BeginObject();
  w.Key("config").String(report.config_name);
  w.Key("algorithm").String(report.algorithm);
  w.Key("seed").Unsigned(report.seed);
  w.Key("trials").BeginArray();
  for (size_t i = 0; i < report.trials.size(); ++i) {
    const sim::TrialMetrics& m = report.trials[i];
    w.BeginObject();
    w.Key("trial").Integer(static_cast<int64_t>(i));
    if (i < report.trial_seeds.size()) w.Key("seed").Unsigned(report.trial_seeds[i]);
    for (int f = 0; f < kFigureCount; ++f) {
      w.Key(FigureName(static_cast<Figure>(f))).Number(FigureValue(m, static_cast<Figure>(f)));
    }
    w.Key("deliveries_per_nest").BeginArray();
    for (int32_t d : m.deliveries_per_nest) w.Integer(d);
    w.EndArray();
    w.Key("deliveries_per_minute").BeginArray();
    for (int32_t d : m.deliveries_per_minute) w.Integer(d);
    w.EndArray();
    w.Key("robots").BeginArray();
    for (const sim::RobotMetrics& r : m.robots) {
      w.BeginObject();
      w.Key("deliveries").Integer(r.deliveries);
      w.Key("pickups").Integer(r.pickups);
      w.Key("collision_s").Number(r.collision_seconds);
      w.Key("travel_s").Number(r.travel_seconds);
      w.Key("search_s").Number(r.search_seconds);
      w.EndObject();
    }
    w.EndArray();
    w.EndObject();
  }
  w.EndArray();
  w.Key("summary").BeginObject();
  for (int f = 0; f < kFigureCount; ++f) {
    const Stat s = FigureStat(report, static_cast<Figure>(f));
    w.Key(FigureName(static_cast<Figure>(f))).BeginObject();
    w.Key("mean").Number(s.mean);
    w.Key("sd").Number(s.sd);
    w.Key("n").Integer(s.n);
    w.EndObject();
  }
  w.EndObject();
  w.EndObject();
  return w.str() + "\n";
}

}  // namespace forage::worker
