// The proximity-vector detector (proximity_sensor.h).
#include "proximity_sensor.h"

#include <bit>
#include <cmath>
#include <cstdint>

namespace forage::sim {

namespace {

// The foot-bot proximity sensor's response to an obstacle at distance d along
// a ray (ARGoS's footbot_proximity_default_sensor): saturated below about
// 1 cm, else inversely proportional to the distance.
constexpr double kSaturationDistance = 0.009889556;  // m
constexpr double kResponseScale = 0.0100527;         // reading x m
constexpr double kResponseOffset = 0.000163144;      // m

// The fast stepper's window (exact). A ray from the body surface with
// direction u (|u|^2 = 1 + e: the heading's length drifts by rounding as turns
// accumulate) meets body j, whose centre lies at offset c (|c| = D), where, for
// p = c.u, the test below has b = r(1 + e) - p, c_ = D^2 - 2rp + r^2 e and
// disc = p^2 - D^2 + r^2 + delta, |delta| <= 3 |e| r (D + r). For bodies not
// overlapping (D >= 2r), a ray with p < sqrt(D^2 - r^2) has c_ > 0, and either
// b > 0 or disc < 0 (for p near r, disc is about -2r^2): it cannot hit. So a
// hit lies within about asin(r / D) <= pi/6 of c's bearing. The fast stepper
// tests only the rays of that window, widened by kBearingSlack (its bearing is
// approximate), and among them skips a ray whose p falls `margin` short of
// the bound, where disc < -2 sqrt(3) r margin + |delta|: a million times any
// rounding of the test's products below zero. Every ray it does test is tested
// with the reference's expressions. Where the margin would be large (huge
// ranges, tiny bodies, drift beyond 1e-6; a real trial's drift stays below
// 1e-8) every ray is tested.
constexpr double kPi = 3.141592653589793;
constexpr double kWindowMargin = 1e-9;  // relative to D + D^2 / r
constexpr double kBearingSlack = 0.01;  // rad, > 2 x BearingApprox's error
constexpr double kMaxDrift = 1e-6;      // of |u|^2 from 1

// The inclusive range of ray indices, possibly beyond [0, rays) by less than
// one turn, and the least projection p of the window above; the whole ring and
// -inf where no window applies.
struct RayWindow {
  static RayWindow WholeRing(int rays) { return {0, rays - 1, -INFINITY}; }
  int first = 0, last = 0;
  double least_p = -INFINITY;
};

// std::floor / std::ceil for |v| < 2^31, inline (without SSE4.1 they are calls).
inline int Floor(double v) {
  const int t = static_cast<int>(v);  // truncation toward zero
  return t > v ? t - 1 : t;
}
inline int Ceil(double v) {
  const int t = static_cast<int>(v);
  return t < v ? t + 1 : t;
}

// `drift` bounds ||u|^2 - 1| over the rays.
inline RayWindow WindowFor(double cx, double cy, double d2, double hx, double hy, double drift,
                           double r, int rays) {
  RayWindow w = RayWindow::WholeRing(rays);
  if (d2 < 4 * r * r || drift > kMaxDrift) return w;
  const double d = std::sqrt(d2);
  const double margin = kWindowMargin * (d + d2 / r) + (d + r) * drift;
  if (margin > 1e-3 * r) return w;  // it would move the window's edge by over 1e-3 rad
  // asin(x) <= x asin(1/2) / (1/2) on [0, 1/2], asin being convex there.
  const double half = kPi / 3 * (r / d) + kBearingSlack;
  const double bearing = BearingApprox(hx * cy - hy * cx, hx * cx + hy * cy);
  // Ray k points (2k + 1) pi / rays left of ahead (InitProximityRays).
  const double per_radian = rays / (2 * kPi);
  const int first = Ceil((bearing - half) * per_radian - 0.5);
  const int last = Floor((bearing + half) * per_radian - 0.5);
  if (last - first + 1 < rays) {
    w.first = first;
    w.last = last;
  }
  w.least_p = std::sqrt(d2 - r * r) - margin;
  return w;
}

}  // namespace

void InitProximityRays(WorldState& s) {
  const int rays = s.m.proximity_rays;
  s.ray_cos.resize(static_cast<size_t>(rays));
  s.ray_sin.resize(static_cast<size_t>(rays));
  for (int k = 0; k < rays; ++k) {
    const double angle = (2 * k + 1) * kPi / rays;
    s.ray_cos[static_cast<size_t>(k)] = std::cos(angle);
    s.ray_sin[static_cast<size_t>(k)] = std::sin(angle);
  }
}

double ProximityReading(double distance) {
  return distance < kSaturationDistance ? 1.0 : kResponseScale / (distance + kResponseOffset);
}

double BearingApprox(double y, double x) {
  // atan(z) ~ z (pi/4 + 0.273 (1 - z)) on [0, 1], within 0.0038 rad,
  // unfolded from the first octant.
  const double ax = std::fabs(x), ay = std::fabs(y);
  const double big = ax > ay ? ax : ay, small = ax > ay ? ay : ax;
  if (big == 0) return 0.0;
  const double z = small / big;
  double a = z * (kPi / 4 + 0.273 * (1 - z));
  if (ay > ax) a = kPi / 2 - a;
  if (x < 0) a = kPi - a;
  return y < 0 ? -a : a;
}

LocalVector ProximityVector(const WorldState& s, size_t i) {
  const int rays = s.m.proximity_rays;
  const double r = s.m.robot_radius, range = s.m.proximity_range;
  const double reach = 2 * r + range;  // the farthest centre distance a ray can see
  const double xi = s.x[i], yi = s.y[i], hx = s.hx[i], hy = s.hy[i];
  // Ray k's direction in the world frame (from the body surface outwards).
  auto ray_x = [&](int k) {
    return hx * s.ray_cos[static_cast<size_t>(k)] - hy * s.ray_sin[static_cast<size_t>(k)];
  };
  auto ray_y = [&](int k) {
    return hx * s.ray_sin[static_cast<size_t>(k)] + hy * s.ray_cos[static_cast<size_t>(k)];
  };
  // Each ray's nearest hit, valid where its bit in `hit_rays` is set.
  constexpr int kWords = (kMaxProximityRays + 63) / 64;
  double nearest[kMaxProximityRays];
  uint64_t hit_rays[kWords] = {};
  bool seen = false;  // an obstacle was in reach
  auto record = [&](int k, double hit) {
    uint64_t& word = hit_rays[k >> 6];
    const uint64_t bit = uint64_t{1} << (k & 63);
    if (hit <= range && (!(word & bit) || hit < nearest[k])) {
      nearest[k] = hit;
      word |= bit;
    }
  };
  const bool windowed = s.stepper == Stepper::kFast;
  // How far the rays' squared length may be from 1: the heading's, plus the
  // rounding of rotating it by a ray's angle.
  const double drift = windowed ? std::fabs(hx * hx + hy * hy - 1) + 1e-15 : 0.0;
  s.grid.ForEachNear(xi, yi, [&](int j) {
    if (static_cast<size_t>(j) == i) return;
    const double cx = s.x[static_cast<size_t>(j)] - xi, cy = s.y[static_cast<size_t>(j)] - yi;
    const double d2 = cx * cx + cy * cy;
    if (d2 >= reach * reach) return;
    seen = true;
    const RayWindow w =
        windowed ? WindowFor(cx, cy, d2, hx, hy, drift, r, rays) : RayWindow::WholeRing(rays);
    for (int ring = w.first; ring <= w.last; ++ring) {
      const int k = ring < 0 ? ring + rays : ring >= rays ? ring - rays : ring;
      const double ux = ray_x(k), uy = ray_y(k);
      if (cx * ux + cy * uy < w.least_p) continue;      // outside body j's window
      const double wx = r * ux - cx, wy = r * uy - cy;  // ray start relative to body j
      const double b = wx * ux + wy * uy;
      const double c = wx * wx + wy * wy - r * r;
      double hit;
      if (c <= 0) {
        hit = 0.0;  // the ray starts inside body j (bodies in contact)
      } else {
        const double disc = b * b - c;
        if (b >= 0 || disc < 0) continue;  // body j is behind the ray or beside it
        hit = -b - std::sqrt(disc);
      }
      record(k, hit);
    }
  });
  // Walls (model.walls): their inner faces at +-wall_face, seen when the
  // robot is within a ray's reach of one.
  const double face = s.wall_face;
  if (s.m.walls && (std::fabs(xi) > face - r - range || std::fabs(yi) > face - r - range)) {
    seen = true;
    for (int k = 0; k < rays; ++k) {
      const double ux = ray_x(k), uy = ray_y(k);
      const double ox = xi + r * ux, oy = yi + r * uy;  // the ray's start
      double hit = INFINITY;
      if (ux > 0) hit = std::fmin(hit, (face - ox) / ux);
      if (ux < 0) hit = std::fmin(hit, (-face - ox) / ux);
      if (uy > 0) hit = std::fmin(hit, (face - oy) / uy);
      if (uy < 0) hit = std::fmin(hit, (-face - oy) / uy);
      if (hit < 0) hit = 0;
      record(k, hit);
    }
  }
  LocalVector v;
  if (!seen) return v;
  // In ray order, as the sum's rounding depends on it.
  for (int word = 0; word < (rays + 63) / 64; ++word) {
    for (uint64_t bits = hit_rays[word]; bits != 0; bits &= bits - 1) {
      const int k = word * 64 + std::countr_zero(bits);
      const double reading = ProximityReading(nearest[k]);
      v.x += reading * s.ray_cos[static_cast<size_t>(k)];
      v.y += reading * s.ray_sin[static_cast<size_t>(k)];
    }
  }
  v.x /= rays;
  v.y /= rays;
  return v;
}

}  // namespace forage::sim
