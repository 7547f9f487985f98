// Motion of the CPFA_ARGOS profile (argos_motion.h).
#include "argos_motion.h"

#include <algorithm>
#include <cmath>

#include "body_motion.h"
#include "motion.h"
#include "proximity_sensor.h"

namespace forage::sim {

namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kDegreesPerRadian = 180.0 / kPi;

// Starts a turn in place of `left_degrees` (negative = to the right). Its
// length is the controller's guess, which the wheel speed need not bear out.
void StartTurn(WorldState& s, size_t i, double left_degrees) {
  ArgosRobots& a = s.argos;
  if (left_degrees == 0.0) {
    StopPrimitive(s, i);
    return;
  }
  a.primitive[i] = left_degrees > 0 ? Primitive::kLeft : Primitive::kRight;
  a.primitive_ticks[i] = std::ceil(a.turn_ticks_per_degree * std::fabs(left_degrees));
}

void StartForward(WorldState& s, size_t i, double metres) {
  ArgosRobots& a = s.argos;
  if (metres <= 0.0) {
    StopPrimitive(s, i);
    return;
  }
  a.primitive[i] = Primitive::kForward;
  a.primitive_ticks[i] = std::ceil(a.forward_ticks_per_metre * metres);
}

void Queue(WorldState& s, size_t i, Primitive p, double size) {
  ArgosRobots& a = s.argos;
  a.has_queued[i] = 1;
  a.queued[i] = p;
  a.queued_size[i] = size;
}

// A stopped robot first queues the primitive toward its destination (a turn
// when the heading is off by more than the tolerance, else the drive there;
// a stop when it is there), and starts it on the next tick.
void NextPrimitive(WorldState& s, size_t i) {
  ArgosRobots& a = s.argos;
  if (!a.has_queued[i]) {
    const double dx = s.dest_x[i] - s.x[i], dy = s.dest_y[i] - s.y[i];
    const double distance = std::sqrt(dx * dx + dy * dy);
    if (distance < s.m.arrival_tolerance) {
      Queue(s, i, Primitive::kStop, 0.0);
      return;
    }
    const double error = WrapToPi(HeadingAngle(s, i) - std::atan2(dy, dx));
    if (error > s.m.heading_tolerance || error < -s.m.heading_tolerance) {
      Queue(s, i, Primitive::kLeft, -error * kDegreesPerRadian);
    } else {
      Queue(s, i, Primitive::kForward, distance);
    }
    return;
  }
  a.has_queued[i] = 0;
  switch (a.queued[i]) {
    case Primitive::kStop:
      StopPrimitive(s, i);
      break;
    case Primitive::kLeft:
    case Primitive::kRight:
      StartTurn(s, i, a.queued_size[i]);
      break;
    case Primitive::kForward:
      StartForward(s, i, a.queued_size[i]);
      break;
  }
}

// The collision test: a proximity vector whose direction lies within the
// front sector. The answer turns away from it by the avoidance angle plus
// the vector's angle, then drives avoidance_forward.
void DetectCollision(WorldState& s, size_t i) {
  const LocalVector v = ProximityVector(s, i);
  if (v.x == 0.0 && v.y == 0.0) return;
  // Clearly beside or behind: the fast stepper spares the atan2.
  if (s.stepper == Stepper::kFast && s.argos.sector.Within(v.y, v.x) == 0) return;
  const double angle = std::atan2(v.y, v.x);
  if (std::fabs(angle) > s.m.collision_half_angle) return;
  ++s.collision_ticks[i];
  StopPrimitive(s, i);
  Queue(s, i, Primitive::kForward, s.m.avoidance_forward);
  const double turn = (s.m.avoidance_turn_extra + std::fabs(angle)) * kDegreesPerRadian;
  StartTurn(s, i, angle <= 0 ? turn : -turn);  // away from the side it is on
}

}  // namespace

double WrapToPi(double angle) {
  while (angle > kPi) angle -= 2 * kPi;
  while (angle <= -kPi) angle += 2 * kPi;
  return angle;
}

void SetArgosDestination(WorldState& s, size_t i, double x, double y) {
  const double limit = s.forage_range;
  if (std::fabs(x) > limit || std::fabs(y) > limit) {
    s.dest_x[i] = s.x[i];
    s.dest_y[i] = s.y[i];
    StartTurn(s, i, -s.m.avoidance_turn_extra * kDegreesPerRadian);
    return;
  }
  s.dest_x[i] = x;
  s.dest_y[i] = y;
}

double HeadingAngle(const WorldState& s, size_t i) { return std::atan2(s.hy[i], s.hx[i]); }

void StopPrimitive(WorldState& s, size_t i) {
  s.argos.primitive[i] = Primitive::kStop;
  s.argos.primitive_ticks[i] = 0.0;
}

void StepPrimitives(WorldState& s, size_t i) {
  ArgosRobots& a = s.argos;
  DetectCollision(s, i);
  if (a.primitive[i] == Primitive::kStop) {
    a.wheels[i] = Primitive::kStop;
    NextPrimitive(s, i);
    return;
  }
  // The tick count is tested before it is counted down, so a primitive of n
  // ticks commands its wheels n times and ends on the tick after.
  if (a.primitive_ticks[i]-- <= 0.0) {
    StopPrimitive(s, i);
  } else {
    a.wheels[i] = a.primitive[i];
  }
}

void ApplyWheels(WorldState& s, size_t i) {
  const ArgosRobots& a = s.argos;
  switch (a.wheels[i]) {
    case Primitive::kStop:
      return;
    case Primitive::kLeft:
    case Primitive::kRight: {
      const double c = a.turn_cos, sn = a.wheels[i] == Primitive::kLeft ? a.turn_sin : -a.turn_sin;
      const double hx = s.hx[i], hy = s.hy[i];
      s.hx[i] = c * hx - sn * hy;
      s.hy[i] = sn * hx + c * hy;
      return;
    }
    case Primitive::kForward:
      break;
  }
  MoveBody(s, i, s.hx[i] * s.step_length, s.hy[i] * s.step_length);
}

}  // namespace forage::sim

namespace forage::sim {

// The fast stepper decides an angle test from cross and dot products only
// when the angle lies at least this far from the threshold, a million times
// the rounding of the reference's atan2 differences; nearer, it asks atan2.
constexpr double kAngleMargin = 1e-9;           // rad
constexpr double kLargestCheapThreshold = 1.5;  // rad

void AngleTest::Init(double threshold) {
  if (threshold <= kAngleMargin || threshold > kLargestCheapThreshold) {
    sin2_in = sin2_out = -1.0;
    return;
  }
  const double in = std::sin(threshold - kAngleMargin), out = std::sin(threshold + kAngleMargin);
  sin2_in = in * in;
  sin2_out = out * out;
}

int AngleTest::Within(double y, double x) const {
  if (sin2_in < 0) return -1;
  const double y2 = y * y, r2 = x * x + y2;
  if (x > 0 && y2 < r2 * sin2_in) return 1;
  // x <= 0: at least pi/2 off, beyond any threshold the test is on for.
  if (x <= 0 || y2 > r2 * sin2_out) return r2 > 0 ? 0 : -1;
  return -1;
}

void ArgosRobots::Init(int robots, const ModelConstants& m, double dt) {
  const size_t n = static_cast<size_t>(robots);
  primitive.assign(n, Primitive::kStop);
  primitive_ticks.assign(n, 0.0);
  has_queued.assign(n, 0);
  queued.assign(n, Primitive::kStop);
  queued_size.assign(n, 0.0);
  wheels.assign(n, Primitive::kStop);
  surveying.assign(n, 0);
  survey_count.assign(n, 0);
  leaving_start.assign(n, 1);
  // Wheels at -v and +v turn a differential-drive robot at 2 v / track.
  const double turn_per_tick = m.turn_efficiency * 2 * m.turn_wheel_speed / m.wheel_track * dt;
  turn_cos = std::cos(turn_per_tick);
  turn_sin = std::sin(turn_per_tick);
  turn_ticks_per_degree = m.turn_arc_per_degree / m.turn_wheel_speed / dt;
  forward_ticks_per_metre = 1.0 / (m.forward_speed * dt);
  // Whole ticks, rounded down as CPFA-ARGoS's integer tick arithmetic does
  // (tps / 2 for half a second); the guard keeps 0.29 s x 100 = 28.999... at 29.
  const auto in_ticks = [&](double seconds) -> int64_t {
    if (!(seconds > 0)) return 0;
    return std::max<int64_t>(1,
                             static_cast<int64_t>(std::floor(seconds * m.ticks_per_second + 1e-9)));
  };
  pheromone_stamp_ticks = in_ticks(m.pheromone_stamp);
  pheromone_refresh_ticks = in_ticks(m.pheromone_refresh);
  sector.Init(m.collision_half_angle);
}

}  // namespace forage::sim
