// The proximity-vector detector (proximity_sensor.h).
#include "proximity_sensor.h"

#include <cmath>

namespace forage::sim {

namespace {

// The foot-bot proximity sensor's response to an obstacle at distance d along
// a ray (ARGoS's footbot_proximity_default_sensor): saturated below about
// 1 cm, else inversely proportional to the distance.
constexpr double kSaturationDistance = 0.009889556;  // m
constexpr double kResponseScale = 0.0100527;         // reading x m
constexpr double kResponseOffset = 0.000163144;      // m

}  // namespace

void InitProximityRays(WorldState& s) {
  constexpr double kPi = 3.141592653589793;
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

LocalVector ProximityVector(const WorldState& s, size_t i) {
  const int rays = s.m.proximity_rays;
  const double r = s.m.robot_radius, range = s.m.proximity_range;
  const double reach = 2 * r + range;  // the farthest centre distance a ray can see
  const double xi = s.x[i], yi = s.y[i], hx = s.hx[i], hy = s.hy[i];
  // Filled on the first obstacle in reach: each ray's nearest hit, and the
  // ray's direction in the world frame (from the body surface outwards).
  double nearest[kMaxProximityRays], ux[kMaxProximityRays], uy[kMaxProximityRays];
  bool seen = false;
  auto first_sight = [&] {
    if (seen) return;
    for (int k = 0; k < rays; ++k) {
      nearest[k] = INFINITY;
      ux[k] = hx * s.ray_cos[static_cast<size_t>(k)] - hy * s.ray_sin[static_cast<size_t>(k)];
      uy[k] = hx * s.ray_sin[static_cast<size_t>(k)] + hy * s.ray_cos[static_cast<size_t>(k)];
    }
    seen = true;
  };
  s.grid.ForEachNear(xi, yi, [&](int j) {
    if (static_cast<size_t>(j) == i) return;
    const double cx = s.x[static_cast<size_t>(j)] - xi, cy = s.y[static_cast<size_t>(j)] - yi;
    if (cx * cx + cy * cy >= reach * reach) return;
    first_sight();
    for (int k = 0; k < rays; ++k) {
      const double wx = r * ux[k] - cx, wy = r * uy[k] - cy;  // ray start relative to body j
      const double b = wx * ux[k] + wy * uy[k];
      const double c = wx * wx + wy * wy - r * r;
      double hit;
      if (c <= 0) {
        hit = 0.0;  // the ray starts inside body j (bodies in contact)
      } else {
        const double disc = b * b - c;
        if (b >= 0 || disc < 0) continue;  // body j is behind the ray or beside it
        hit = -b - std::sqrt(disc);
      }
      if (hit <= range && hit < nearest[k]) nearest[k] = hit;
    }
  });
  // Walls (model.walls): their inner faces at +-wall_face, seen when the
  // robot is within a ray's reach of one.
  const double face = s.wall_face;
  if (s.m.walls && (std::fabs(xi) > face - r - range || std::fabs(yi) > face - r - range)) {
    first_sight();
    for (int k = 0; k < rays; ++k) {
      const double ox = xi + r * ux[k], oy = yi + r * uy[k];  // the ray's start
      double hit = INFINITY;
      if (ux[k] > 0) hit = std::fmin(hit, (face - ox) / ux[k]);
      if (ux[k] < 0) hit = std::fmin(hit, (-face - ox) / ux[k]);
      if (uy[k] > 0) hit = std::fmin(hit, (face - oy) / uy[k]);
      if (uy[k] < 0) hit = std::fmin(hit, (-face - oy) / uy[k]);
      if (hit < 0) hit = 0;
      if (hit <= range && hit < nearest[k]) nearest[k] = hit;
    }
  }
  LocalVector v;
  if (!seen) return v;
  for (int k = 0; k < rays; ++k) {
    if (nearest[k] == INFINITY) continue;
    const double reading = ProximityReading(nearest[k]);
    v.x += reading * s.ray_cos[static_cast<size_t>(k)];
    v.y += reading * s.ray_sin[static_cast<size_t>(k)];
  }
  v.x /= rays;
  v.y /= rays;
  return v;
}

}  // namespace forage::sim
