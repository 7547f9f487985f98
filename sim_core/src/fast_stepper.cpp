// The fast stepper: the reference model (reference_stepper.cpp) with the work
// that cannot change anything left out, bit-identical in every result.
//
// 1. Neighbour lists instead of grid scans. Every move is at most
//    closing_per_tick / 2 long, so two robots at distance D are at least
//    D - k x closing_per_tick apart k ticks later. A robot's list holds, with
//    their squared distances, the robots near it when it was built; every
//    robot left out is at least `reach` away, so until one could have closed
//    the gap to clear_distance the list is complete for the front-sector scan
//    and the contact check. Two ways of building it:
//    - up to NeighbourLists::kAllPairsMaxRobots robots, from the distance to
//      every robot (cheaper than the grid there): the robots within
//      clear_distance + kListTicks ticks of closing, `reach` being exactly
//      the nearest of the others, so an isolated robot's list lasts until
//      somebody could really have come near (a list with members lasts at
//      most kMaxListTicks more ticks);
//    - in larger swarms, from the robot's 5 x 5 block of grid cells (3 x 3 in
//      a crowd), `reach` being what the block covers; a list with nobody in
//      it is extended by proving a larger box empty with the grid's
//      occupancy bits, for up to a few hundred ticks.
// 2. Heading tests without atan2: the heading error is compared with the
//    tolerance and the turn step through its squared sine (cross and dot
//    products) with a relative margin; atan2 is called only when the cheap
//    test is too close to call or the exact angle is needed (a partial turn).
// 3. A tight per-robot motion function over raw array pointers taken once per
//    tick, with the rare events (a manoeuvre starting or ending, a partial
//    turn, a blocked move) left to the primitives shared with the reference.
//    Choices that differ from robot to robot (the turn's side, the mode's
//    time counter, which robots are near in a list built from all pairs) are
//    made without branches: mispredicted branches, not arithmetic, are most
//    of the cost of a crowded tick.
// Whatever is computed is computed by the same expressions as in the
// reference. Tests: tests/sim_core/golden_test.cpp, fast_path_test.cpp.
#include <algorithm>
#include <cmath>

#include "controller.h"
#include "motion.h"
#include "neighbour_lists.h"

namespace forage::sim {

namespace {

// The largest box, in cells of half-width, that the bound of an isolated
// robot looks for: 16 cells of the default 0.25 m grid is 4 m, ~190 ticks.
constexpr int kMaxEmptyBoxCells = 16;
// A list that held more robots than this marks a crowd (see BuildFromGrid).
constexpr int kCrowd = 8;
// A list from all pairs holds every robot that could come within
// clear_distance in this many ticks (in a crowd, kCrowdListTicks), so it
// lasts at least that long; one with members is used for at most
// kMaxListTicks ticks after the one it was built on, before robots that have
// moved away clutter it.
constexpr int kListTicks = 8;
constexpr int kCrowdListTicks = 4;
constexpr int64_t kMaxListTicks = 32;

// The arrays and constants of the motion phase, read once per tick. The
// vectors never reallocate during a step; keeping their data pointers in
// locals spares reloading them after every byte-sized store.
struct Motion {
  explicit Motion(WorldState& state)
      : s(state),
        x(state.x.data()),
        y(state.y.data()),
        hx(state.hx.data()),
        hy(state.hy.data()),
        dest_x(state.dest_x.data()),
        dest_y(state.dest_y.data()),
        driving(state.driving.data()),
        avoid(state.avoid.data()),
        mode(state.mode.data()),
        collision_ticks(state.collision_ticks.data()),
        tick(state.tick) {}

  WorldState& s;
  double* x;
  double* y;
  double* hx;
  double* hy;
  double* dest_x;
  double* dest_y;
  uint8_t* driving;
  Avoid* avoid;
  RobotMode* mode;
  int64_t* collision_ticks;
  int64_t tick;
};

enum class HeadingCall : uint8_t { kAligned, kFullTurn, kUnsure };

// Classifies the heading error atan2(c, d) toward (dx, dy): within the
// tolerance, a full turn step (*left: to the left), or too close to call.
// The side is set without a branch: it differs from robot to robot.
inline HeadingCall ClassifyHeading(const Motion& v, size_t i, double dx, double dy, bool* left) {
  const double c = v.hx[i] * dy - v.hy[i] * dx;  // |h||v| sin(error)
  const double d = v.hx[i] * dx + v.hy[i] * dy;  // |h||v| cos(error)
  *left = c > 0;
  if (d > 0) {
    const double c2 = c * c;
    const double r2 = c2 + d * d;
    if (c2 < r2 * v.s.sin2_aligned) return HeadingCall::kAligned;
    if (v.s.sin2_full_turn >= 0 && c2 > r2 * v.s.sin2_full_turn) return HeadingCall::kFullTurn;
    return HeadingCall::kUnsure;
  }
  // |error| > pi/2, beyond any threshold the cheap test is used for.
  if (d < 0 && c != 0 && v.s.sin2_full_turn >= 0) return HeadingCall::kFullTurn;
  return HeadingCall::kUnsure;
}

// +-1 for a turn to the right (index 0) or left (1): a multiplication by it
// is exact, and the lookup is not a branch the predictor would have to learn
// (turn directions differ from robot to robot).
constexpr double kTurnSign[2] = {-1.0, 1.0};

// RotateBy(+-turn_step): the same products with the precomputed sine and cosine.
inline void TurnFullStep(const Motion& v, size_t i, bool left) {
  const double c = v.s.cos_turn, sn = v.s.sin_turn * kTurnSign[left ? 1 : 0];
  const double hx = v.hx[i], hy = v.hy[i];
  v.hx[i] = c * hx - sn * hy;
  v.hy[i] = sn * hx + c * hy;
}

// Ends a rebuild of robot i's list: every robot left out is at least `reach`
// away, so the list holds while none can have closed the gap to
// clear_distance.
void SetValidity(WorldState& s, size_t i, double reach) {
  if (reach < s.clear_distance) {  // too near to prove anything: scan the grid this tick
    s.neighbours.MarkOverflowed(i);
    s.neighbours.SetValidUntil(i, s.tick + 1);
    return;
  }
  // Truncation is floor for the non-negative quotient.
  const double ticks = (reach - s.clear_distance) / s.closing_per_tick;
  s.neighbours.SetValidUntil(i, ticks >= static_cast<double>(s.total_ticks)
                                    ? s.total_ticks + 1
                                    : s.tick + 1 + static_cast<int64_t>(ticks));
}

// Robot i's list from its squared distance d2[j] to every robot j (d2[i] =
// infinity): those within `listed` (m), the rest bounded by the nearest of
// them. Returns false, changing nothing, when more robots are within `listed`
// than a list holds.
bool ListFromDistances(WorldState& s, size_t i, const double* d2, double listed) {
  const double listed_d2 = listed * listed;
  int32_t* members = s.neighbours.scratch_members();
  double* kept2 = s.neighbours.scratch_kept2();
  const int n = s.n;
  int count = 0;
  double excluded_d2 = INFINITY;
  // Without branches: which robots are near differs from robot to robot, and
  // in a crowd many are.
  for (int j = 0; j < n; ++j) {
    const double dj = d2[j];
    const bool near = dj < listed_d2;
    members[count] = j;
    kept2[count] = dj;
    count += static_cast<int>(near);
    excluded_d2 = std::min(excluded_d2, near ? INFINITY : dj);
  }
  if (count > NeighbourLists::kCapacity) return false;
  s.neighbours.Assign(i, s.tick, members, kept2, count);
  SetValidity(s, i, std::sqrt(excluded_d2));
  if (count > 0) {
    s.neighbours.SetValidUntil(i,
                               std::min(s.neighbours.valid_until(i), s.tick + 1 + kMaxListTicks));
  }
  return true;
}

// Robot i's list in a swarm of up to kAllPairsMaxRobots, from its distance to
// every other robot (a few vectorised operations each, cheaper there than
// walking the grid's cells). The nearest robot left out is known exactly, so
// the list of an isolated robot lasts until somebody could really have come
// near. Where too many robots are near, a smaller radius is tried; where
// even that overflows, the list is marked so for one tick (grid scans).
void BuildFromAllPairs(WorldState& s, size_t i) {
  const double xi = s.x[i], yi = s.y[i];
  const double* x = s.x.data();
  const double* y = s.y.data();
  double* d2 = s.neighbours.scratch_distance2();
  for (int j = 0; j < s.n; ++j) {
    const double rx = x[j] - xi, ry = y[j] - yi;
    d2[j] = rx * rx + ry * ry;
  }
  d2[i] = INFINITY;  // not its own neighbour
  if (ListFromDistances(s, i, d2, s.clear_distance + kListTicks * s.closing_per_tick)) return;
  // A crowd: list the robots that matter for a few ticks only.
  if (ListFromDistances(s, i, d2, s.clear_distance + kCrowdListTicks * s.closing_per_tick)) {
    return;
  }
  s.neighbours.Clear(i, s.tick);
  s.neighbours.MarkOverflowed(i);
  s.neighbours.SetValidUntil(i, s.tick + 1);
}

// Rebuilds robot i's list from its block of grid cells (see the file comment).
void BuildFromGrid(WorldState& s, size_t i) {
  const double xi = s.x[i], yi = s.y[i];
  // In a crowd a list serves few scans before it expires: build it from the
  // 3 x 3 block only (what one reference scan costs); elsewhere from the
  // 5 x 5 block, which keeps it valid longer.
  const int previous = s.neighbours.count(i);
  const int box = previous < 0 || previous > kCrowd ? 1 : 2;
  const double listed = s.grid.BoxCoverage(xi, yi, box);
  const double listed_d2 = listed * listed;
  double excluded_d2 = INFINITY;  // the nearest robot of the block left out
  s.neighbours.Clear(i, s.tick);
  s.grid.ForEachInBox(xi, yi, box, [&](int j) {
    if (static_cast<size_t>(j) == i) return;
    const double rx = s.x[static_cast<size_t>(j)] - xi, ry = s.y[static_cast<size_t>(j)] - yi;
    const double d2 = rx * rx + ry * ry;
    if (d2 < listed_d2) {
      s.neighbours.Add(i, j, d2);
    } else if (d2 < excluded_d2) {
      excluded_d2 = d2;
    }
  });
  const double excluded = std::sqrt(excluded_d2);
  double reach = excluded < listed ? excluded : listed;
  if (excluded > listed) {
    const double beyond = s.grid.RingCoverage(xi, yi, box, kMaxEmptyBoxCells, excluded);
    reach = beyond < excluded ? beyond : excluded;
  }
  SetValidity(s, i, reach);
}

// Rebuilds robot i's neighbour list (see the file comment).
[[gnu::noinline]] void BuildNeighbourList(WorldState& s, size_t i) {
  if (s.n <= NeighbourLists::kAllPairsMaxRobots) {
    BuildFromAllPairs(s, i);
  } else {
    BuildFromGrid(s, i);
  }
}

// How far every listed robot may have closed in since robot i's list was
// built: members listed at least clear_distance + this away cannot matter.
// Returned squared, as the list keeps squared distances.
inline double ListCutoff2(const Motion& v, size_t i) {
  const double cutoff =
      v.s.clear_distance +
      static_cast<double>(v.tick - v.s.neighbours.built_at(i)) * v.s.closing_per_tick;
  return cutoff * cutoff;
}

// DetectFront over robot i's neighbour list (rebuilt first if it expired):
// the same answer, since every robot within collision_distance is listed.
// Sets *contact_possible when a listed robot may be within contact distance
// of this tick's move. With an overflowed list, scans the grid instead.
inline int FrontRobot(const Motion& v, size_t i, double* bearing, bool* contact_possible) {
  const NeighbourLists& lists = v.s.neighbours;
  if (v.tick >= lists.valid_until(i)) BuildNeighbourList(v.s, i);
  const int n = lists.count(i);
  if (n == 0) {
    *contact_possible = false;
    return -1;
  }
  if (n < 0) {  // overflowed
    *contact_possible = true;
    return DetectFront(v.s, i, bearing);
  }
  // Every member is checked (a test of which ones are still near enough to
  // matter would cost more in mispredicted branches than it saves).
  const int32_t* members = lists.members(i);
  int best = -1;
  double best_d2 = v.s.collision_d2;
  double nearest_d2 = INFINITY;
  const double xi = v.x[i], yi = v.y[i], hx = v.hx[i], hy = v.hy[i];
  for (int k = 0; k < n; ++k) {
    const int j = members[k];
    const double rx = v.x[static_cast<size_t>(j)] - xi, ry = v.y[static_cast<size_t>(j)] - yi;
    const double d2 = rx * rx + ry * ry;
    if (d2 < nearest_d2) nearest_d2 = d2;
    if (d2 >= best_d2 && !(d2 == best_d2 && j < best)) continue;
    const double ahead = hx * rx + hy * ry;
    if (ahead < std::sqrt(d2) * v.s.cos_sector) continue;  // outside the front sector
    best = j;
    best_d2 = d2;
  }
  *contact_possible = nearest_d2 < v.s.contact_clear_d2;
  if (best >= 0) *bearing = BearingTo(v.s, i, static_cast<size_t>(best));
  return best;
}

// FindBlocker over robot i's neighbour list. The reference takes the first
// blocker in grid order; when more than one robot blocks, so does this.
inline int ListedBlocker(const Motion& v, size_t i, double nx, double ny) {
  const NeighbourLists& lists = v.s.neighbours;
  if (lists.overflowed(i)) return FindBlocker(v.s, i, nx, ny);
  const double cutoff2 = ListCutoff2(v, i);
  const int32_t* members = lists.members(i);
  const double* listed_at = lists.distances2(i);
  int hit = -1;
  for (int k = 0, n = lists.count(i); k < n; ++k) {
    if (listed_at[k] >= cutoff2) continue;
    const size_t j = static_cast<size_t>(members[k]);
    const double dx = v.x[j] - nx, dy = v.y[j] - ny;
    const double d2 = dx * dx + dy * dy;
    if (d2 >= v.s.contact_d2) continue;
    const double ox = v.x[j] - v.x[i], oy = v.y[j] - v.y[i];
    if (!(d2 < ox * ox + oy * oy)) continue;
    if (hit >= 0) return FindBlocker(v.s, i, nx, ny);
    hit = members[k];
  }
  return hit;
}

// One forward move, as the reference's TryForward and Forward but checking the
// listed robots only: a robot in the way starts (or restarts) the avoidance
// manoeuvre.
[[gnu::always_inline]] inline MoveOutcome Forward(const Motion& v, size_t i, double distance,
                                                  bool contact_possible) {
  const double nx = v.x[i] + v.hx[i] * distance;
  const double ny = v.y[i] + v.hy[i] * distance;
  if (std::fabs(nx) > v.s.body_limit || std::fabs(ny) > v.s.body_limit) {
    return MoveOutcome::kBlockedByWall;
  }
  if (contact_possible) {
    const int blocker = ListedBlocker(v, i, nx, ny);
    if (blocker >= 0) {
      StartAvoidance(v.s, i, BearingTo(v.s, i, static_cast<size_t>(blocker)));
      return MoveOutcome::kBlockedByRobot;
    }
  }
  v.x[i] = nx;
  v.y[i] = ny;
  v.s.grid.Update(static_cast<int>(i), nx, ny);
  return MoveOutcome::kMoved;
}

inline void ContinueAvoidance(const Motion& v, size_t i) {
  WorldState& s = v.s;
  ++v.collision_ticks[i];
  if (v.avoid[i] == Avoid::kTurning) {
    const double left = s.avoid_turn[i];
    if (std::fabs(left) <= s.turn_step) {
      RotateBy(s, i, left);
      s.avoid_turn[i] = 0.0;  // left - left
    } else {
      const bool to_left = left > 0;
      TurnFullStep(v, i, to_left);
      // left - (+-turn_step), the sign looked up as in TurnFullStep.
      s.avoid_turn[i] = left - kTurnSign[to_left ? 1 : 0] * s.turn_step;
    }
    if (s.avoid_turn[i] == 0.0) {
      if (s.avoid_forward[i] > 0) {
        v.avoid[i] = Avoid::kForward;
      } else {
        EndAvoidance(s, i);
      }
    }
    return;
  }
  double bearing = 0.0;
  bool contact_possible = true;
  if (FrontRobot(v, i, &bearing, &contact_possible) >= 0) {
    StartAvoidance(s, i, bearing);
    return;
  }
  const double step = std::fmin(s.step_length, s.avoid_forward[i]);
  switch (Forward(v, i, step, contact_possible)) {
    case MoveOutcome::kMoved:
      s.avoid_forward[i] -= step;
      if (s.avoid_forward[i] <= 1e-12) EndAvoidance(s, i);
      break;
    case MoveOutcome::kBlockedByWall:
      EndAvoidance(s, i);
      break;
    case MoveOutcome::kBlockedByRobot:
      break;
  }
}

inline void MoveRobot(const Motion& v, size_t i) {
  if (v.avoid[i] != Avoid::kNone) {
    ContinueAvoidance(v, i);
    return;
  }
  const double dx = v.dest_x[i] - v.x[i], dy = v.dest_y[i] - v.y[i];
  const double d2 = dx * dx + dy * dy;
  if (!v.driving[i]) {
    if (d2 <= v.s.arrival_d2) return;  // arrived: idle
    bool left = false;
    switch (ClassifyHeading(v, i, dx, dy, &left)) {
      case HeadingCall::kFullTurn:
        TurnFullStep(v, i, left);
        return;
      case HeadingCall::kAligned:
        break;
      case HeadingCall::kUnsure: {
        const double error = HeadingError(v.s, i, dx, dy);
        if (std::fabs(error) > v.s.m.heading_tolerance) {
          TurnToward(v.s, i, error);
          return;
        }
        break;
      }
    }
    v.driving[i] = 1;
  }
  double bearing = 0.0;
  bool contact_possible = true;
  if (FrontRobot(v, i, &bearing, &contact_possible) >= 0) {
    ++v.collision_ticks[i];
    StartAvoidance(v.s, i, bearing);
    return;
  }
  const double dist = std::sqrt(d2);
  if (dist <= 0.0) {
    v.driving[i] = 0;
    return;
  }
  // Straight run: aim exactly at the destination, stop on it when it is less
  // than a tick away (as in the reference).
  if (dist > 1e-6) {
    v.hx[i] = dx / dist;
    v.hy[i] = dy / dist;
  }
  const bool lands = dist <= v.s.step_length + 1e-9;
  switch (Forward(v, i, lands ? dist : v.s.step_length, contact_possible)) {
    case MoveOutcome::kMoved:
      if (lands) v.driving[i] = 0;
      break;
    case MoveOutcome::kBlockedByRobot:
      ++v.collision_ticks[i];
      break;
    case MoveOutcome::kBlockedByWall:
      v.driving[i] = 0;
      break;
  }
}

// ControlRobot, skipped on the ticks where it provably does nothing. Outside
// decision and scan ticks it acts only on a robot that has arrived (idle at
// its destination: Arrived) or, returning, is inside its nest; every other
// mode and state falls through its switch untouched. Both tests are the
// controller's own expressions, so this skips exactly the calls that would
// do nothing. They are combined without branches: modes and states differ
// from robot to robot, but a robot that needs the controller is rare (once
// per leg of a trip), so the one branch left is predicted well.
inline void ControlRobotFast(const Motion& v, size_t i, bool decide, bool scan) {
  if (!decide && !scan) {
    const bool under_way = (v.driving[i] | static_cast<uint8_t>(v.avoid[i])) != 0;
    const double ax = v.dest_x[i] - v.x[i], ay = v.dest_y[i] - v.y[i];
    const bool arrived = !under_way & (ax * ax + ay * ay <= v.s.arrival_d2);
    const Point c = v.s.nests[static_cast<size_t>(v.s.return_nest[i])];
    const double nx = v.x[i] - c.x, ny = v.y[i] - c.y;
    const bool home =
        (v.mode[i] == RobotMode::kReturning) & (nx * nx + ny * ny <= v.s.nest_radius2);
    if (!(arrived | home)) return;
  }
  ControlRobot(v.s, static_cast<int>(i), decide, scan);
}

}  // namespace

void FastStep(WorldState& s) {
  const Motion motion(s);
  StepWorld(
      s,
      [&motion](int i, bool decide, bool scan) {
        ControlRobotFast(motion, static_cast<size_t>(i), decide, scan);
      },
      [&motion](int i) { MoveRobot(motion, static_cast<size_t>(i)); });
}

}  // namespace forage::sim
