// Moving a body among others (body_motion.h).
#include "body_motion.h"

#include <cmath>

#include "motion.h"

namespace forage::sim {

namespace {

// The bodies one push moves, in order, with where each was, so that a push
// that does not clear its way can be taken back whole.
struct PushChain {
  size_t bodies[kMaxContactDepth + 1];  // the mover first, then each pushed body
  double from_x[kMaxContactDepth + 1], from_y[kMaxContactDepth + 1];
  int members = 0;  // bodies on the chain (the mover and those being pushed)
  int moved = 0;    // of which moved so far, by index in `moves`
  size_t moves[kMaxContactDepth + 1];

  bool Holds(size_t j) const {
    for (int k = 0; k < members; ++k) {
      if (bodies[k] == j) return true;
    }
    return false;
  }
  void Moved(WorldState& s, size_t j) {
    from_x[moved] = s.x[j];
    from_y[moved] = s.y[j];
    moves[moved++] = j;
  }
  // Puts every body moved since `mark` moves back, last first.
  void TakeBack(WorldState& s, int mark) {
    while (moved > mark) {
      --moved;
      const size_t j = moves[moved];
      s.x[j] = from_x[moved];
      s.y[j] = from_y[moved];
      s.grid.Update(static_cast<int>(j), s.x[j], s.y[j]);
    }
  }
};

// Moves body j by (dx, dy) unless that leaves the body limit or overlaps a
// body. A body in the way that is not already on the chain is pushed in turn
// (its share of the move, as in MoveBody) while `depth` allows; if j's way
// is still not clear, that push is taken back. Returns whether j moved.
bool PushBody(WorldState& s, size_t j, double dx, double dy, int depth, PushChain& chain) {
  const double px = s.x[j] + dx, py = s.y[j] + dy;
  if (std::fabs(px) > s.body_limit || std::fabs(py) > s.body_limit) return false;
  int blocker = FindBlocker(s, j, px, py);
  if (blocker >= 0 && depth > 1 && !chain.Holds(static_cast<size_t>(blocker))) {
    const size_t k = static_cast<size_t>(blocker);
    const double nx = s.x[k] - s.x[j], ny = s.y[k] - s.y[j];
    const double norm = std::sqrt(nx * nx + ny * ny);
    if (norm > 0) {
      const double ux = nx / norm, uy = ny / norm;
      const double push = (dx * ux + dy * uy) * s.m.contact_push;
      const int mark = chain.moved;
      chain.bodies[chain.members++] = j;
      if (push > 0 && PushBody(s, k, push * ux, push * uy, depth - 1, chain)) {
        blocker = FindBlocker(s, j, px, py);
        if (blocker >= 0) chain.TakeBack(s, mark);
      }
      --chain.members;
    }
  }
  if (blocker >= 0) return false;
  chain.Moved(s, j);
  s.x[j] = px;
  s.y[j] = py;
  s.grid.Update(static_cast<int>(j), px, py);
  return true;
}

}  // namespace

void MoveBody(WorldState& s, size_t i, double mx, double my) {
  const int blocker = FindBlocker(s, i, s.x[i] + mx, s.y[i] + my);
  if (blocker >= 0) {
    // Slide along the other body, and push it ahead by a share of the part of
    // the move that goes into it, if nothing stops it (or what stops it can
    // be pushed in turn, model.contact_depth bodies deep).
    const size_t j = static_cast<size_t>(blocker);
    const double nx = s.x[j] - s.x[i], ny = s.y[j] - s.y[i];
    const double norm = std::sqrt(nx * nx + ny * ny);
    if (norm > 0) {
      const double ux = nx / norm, uy = ny / norm;
      const double into = mx * ux + my * uy;
      mx = (mx - into * ux) * s.m.contact_slide;
      my = (my - into * uy) * s.m.contact_slide;
      const double push = into * s.m.contact_push;
      PushChain chain;
      chain.bodies[chain.members++] = i;
      if (push > 0 && PushBody(s, j, push * ux, push * uy, s.m.contact_depth, chain)) {
        mx += push * ux;
        my += push * uy;
      }
    }
    if (mx == 0.0 && my == 0.0) return;
    if (FindBlocker(s, i, s.x[i] + mx, s.y[i] + my) >= 0) return;
  }
  const double nx = s.x[i] + mx, ny = s.y[i] + my;
  if (std::fabs(nx) > s.body_limit || std::fabs(ny) > s.body_limit) return;
  s.x[i] = nx;
  s.y[i] = ny;
  s.grid.Update(static_cast<int>(i), nx, ny);
}

}  // namespace forage::sim
