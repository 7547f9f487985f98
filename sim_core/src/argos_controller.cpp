// The CPFA_ARGOS profile's controller and tick (argos_controller.h).
#include "argos_controller.h"

#include <cmath>

#include "argos_motion.h"
#include "controller.h"

namespace forage::sim {

namespace {

constexpr double kPi = 3.141592653589793;
// CPFA-ARGoS's survey headings are multiples of 3.14 / 2, not of pi / 2.
constexpr double kSurveyQuarterTurn = 3.14 / 2;
constexpr int kSurveyHeadings = 5;  // 0, 1/4, 1/2, 3/4 and a whole turn

double DistanceToDestination(const WorldState& s, size_t i) {
  const double dx = s.dest_x[i] - s.x[i], dy = s.dest_y[i] - s.y[i];
  return std::sqrt(dx * dx + dy * dy);
}

void StepToward(WorldState& s, size_t i, double heading) {
  SetArgosDestination(s, i, s.x[i] + s.m.search_step * std::cos(heading),
                      s.y[i] + s.m.search_step * std::sin(heading));
}

// An informed step turns by N(0, sigma) wrapped into [-pi, pi], where sigma
// decays from 4 pi to USV over the search's steps.
double InformedTurn(WorldState& s, size_t i) {
  const double w = s.genome.usv;
  const double t = s.search_steps[i]++;
  const double sigma = w + (4 * kPi - w) * std::exp(-s.genome.risd * t);
  return WrapAngle(sigma * s.rng.Normal());
}

void Depart(WorldState& s, size_t i, bool half_second) {
  ArgosRobots& a = s.argos;
  if (half_second && !s.informed[i]) {
    if (!a.leaving_start[i] && s.rng.Uniform() < s.genome.pss) {
      StopPrimitive(s, i);
      s.mode[i] = RobotMode::kSearching;
      s.search_steps[i] = 0;
      StepToward(s, i, HeadingAngle(s, i) + s.genome.usv * s.rng.Normal());
    } else if (DistanceToDestination(s, i) < s.m.arrival_tolerance) {
      a.leaving_start[i] = 0;
      SetBorderDestination(s, static_cast<int>(i));
    }
  }
  if (s.informed[i] && DistanceToDestination(s, i) < s.m.arrival_tolerance) {
    s.mode[i] = RobotMode::kSearching;
    s.search_steps[i] = 0;
  }
}

void Search(WorldState& s, size_t i) {
  const int target = TargetInReach(s, i);
  if (target >= 0) {
    PickUp(s, static_cast<int>(i), target);
    s.argos.surveying[i] = 1;
    s.argos.survey_count[i] = 0;
    return;
  }
  const double dx = s.dest_x[i] - s.x[i], dy = s.dest_y[i] - s.y[i];
  // CPFA-ARGoS compares the squared distance with the distance tolerance, so
  // a step counts as done within sqrt(0.05) = 0.22 m: almost always.
  if (dx * dx + dy * dy >= s.m.arrival_tolerance) return;
  if (s.rng.Uniform() < s.genome.prn) {
    StartReturn(s, static_cast<int>(i));
    return;
  }
  if (!s.informed[i]) {
    StepToward(s, i, HeadingAngle(s, i) + s.genome.usv * s.rng.Normal());
  } else if (DistanceToDestination(s, i) < s.m.arrival_tolerance) {
    StepToward(s, i, HeadingAngle(s, i) + InformedTurn(s, i));
  }
}

// After a pickup: face each survey heading in turn (each counts once the
// heading is within the tolerance), then head for the nest.
void Survey(WorldState& s, size_t i) {
  ArgosRobots& a = s.argos;
  if (a.survey_count[i] < kSurveyHeadings) {
    const double heading = a.survey_count[i] * kSurveyQuarterTurn;
    StepToward(s, i, heading);
    if (std::fabs(WrapToPi(HeadingAngle(s, i) - heading)) < s.m.heading_tolerance) {
      ++a.survey_count[i];
    }
    return;
  }
  a.surveying[i] = 0;
  a.survey_count[i] = 0;
  const Point c = s.nests[static_cast<size_t>(s.return_nest[i])];
  SetDestination(s, static_cast<int>(i), c.x, c.y);
}

// The pheromones' time during a step, s. CPFA-ARGoS's clock reads 1 at the
// first step, and its stamps and refreshes count on it. With neither stamps
// nor refreshes the profile keeps the time it was calibrated with, the step's
// start.
double PheromoneClock(const WorldState& s) {
  if (s.argos.pheromone_stamp_ticks == 0 && s.argos.pheromone_refresh_ticks == 0) return s.now();
  return static_cast<double>(s.tick + 1) * s.dt;
}

// A new waypoint's time: the clock in whole units of the stamp (CPFA-ARGoS:
// seconds, by integer division of the tick).
double PheromoneLayTime(const WorldState& s) {
  const int64_t stamp = s.argos.pheromone_stamp_ticks;
  if (stamp == 0) return PheromoneClock(s);
  return static_cast<double>((s.tick + 1) / stamp * stamp) * s.dt;
}

void Return(WorldState& s, size_t i) {
  if (StrictlyInReturnNest(s, i)) {
    ArriveAtNest(s, static_cast<int>(i), PheromoneClock(s), PheromoneLayTime(s));
  }
}

}  // namespace

void ControlArgosRobot(WorldState& s, size_t i, bool half_second) {
  switch (s.mode[i]) {
    case RobotMode::kDeparting:
      Depart(s, i, half_second);
      break;
    case RobotMode::kSearching:
      if (half_second) Search(s, i);
      break;
    case RobotMode::kReturning:
      if (s.argos.surveying[i]) {
        Survey(s, i);
      } else {
        Return(s, i);
      }
      break;
  }
}

void ArgosStep(WorldState& s) {
  for (size_t i = 0; i < static_cast<size_t>(s.n); ++i) {
    if (!s.frozen[i]) ApplyWheels(s, i);
  }
  // ARGoS's clock reads 1 at the first control step.
  const int64_t half_second_ticks = s.m.ticks_per_second / 2 > 0 ? s.m.ticks_per_second / 2 : 1;
  const bool half_second = (s.tick + 1) % half_second_ticks == 0;
  // CPFA-ARGoS refreshes its pheromone weights before the controllers run.
  const int64_t refresh = s.argos.pheromone_refresh_ticks;
  if (refresh > 0 && (s.tick + 1) % refresh == 0) s.pheromones.Refresh(PheromoneClock(s));
  for (size_t i = 0; i < static_cast<size_t>(s.n); ++i) {
    if (s.frozen[i]) continue;
    ControlArgosRobot(s, i, half_second);
    StepPrimitives(s, i);
    CountModeTick(s, i);
  }
  s.pheromones.Expire(PheromoneClock(s));
  ++s.tick;
}

}  // namespace forage::sim
