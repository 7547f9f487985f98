#include "forage/worker/reports/svg_render.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <vector>

namespace forage::worker {

namespace {

constexpr double kPixelsPerMetre = 50.0;
constexpr double kMargin = 20.0;      // px around the arena
constexpr double kTitleBand = 24.0;   // px above the arena for the title line
constexpr double kLegendBand = 44.0;  // px below the arena for the legend and scale bar
constexpr int kMaxPathPoints = 2000;  // per robot
constexpr int kTrailChunks = 6;       // a trail fades in this many steps, oldest faintest

// Distinct path colours (a qualitative palette), cycled over robots.
const char* const kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b",
                                "#e377c2", "#17becf", "#bcbd22", "#7f7f7f", "#393b79"};
constexpr int kPaletteSize = sizeof kPalette / sizeof kPalette[0];

// Waypoint colour by strength: pale yellow (weak) to deep red (fresh).
std::string StrengthColour(double strength) {
  const double s = std::clamp(strength, 0.0, 1.0);
  const int g = static_cast<int>(std::lround(220 - 200 * s));
  const int b = static_cast<int>(std::lround(120 - 110 * s));
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", 230, g, b);
  return buf;
}

class Svg {
 public:
  explicit Svg(double arena) : half_(arena / 2) {}
  double X(double x) const { return kMargin + (x + half_) * kPixelsPerMetre; }
  double Y(double y) const {  // +y is up
    return kMargin + kTitleBand + (half_ - y) * kPixelsPerMetre;
  }
  double Len(double m) const { return m * kPixelsPerMetre; }
  double Width() const { return 2 * kMargin + 2 * half_ * kPixelsPerMetre; }
  double Height() const { return Width() + kTitleBand + kLegendBand; }
  double LegendY() const { return Width() + kTitleBand + 4; }  // top of the legend band

  __attribute__((format(printf, 2, 3))) void Add(const char* format, ...) {
    char buf[1024];
    va_list args;
    va_start(args, format);
    std::vsnprintf(buf, sizeof buf, format, args);
    va_end(args);
    out_ += buf;
  }
  std::string& out() { return out_; }

 private:
  double half_;
  std::string out_;
};

std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

// The legend below the arena: one swatch per kind of mark, and a scale bar.
void AddLegend(Svg& svg, double arena_size, double trail_seconds) {
  const double y = svg.LegendY() + 14;
  svg.Add("<g id=\"legend\" font-family=\"sans-serif\" font-size=\"11\">\n");
  double x = kMargin;
  auto label = [&](const char* text) {
    svg.Add("<text x=\"%.1f\" y=\"%.1f\">%s</text>\n", x + 15, y + 4, text);
    x += 15 + 6.0 * static_cast<double>(std::string(text).size()) + 16;
  };
  svg.Add(
      "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"6\" fill=\"#ff000022\" stroke=\"red\" "
      "stroke-width=\"2\"/>\n",
      x + 4, y);
  label("nest");
  svg.Add("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"1.6\" fill=\"black\"/>\n", x + 6, y);
  label("target");
  svg.Add("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4.3\" fill=\"#3366ff\" stroke=\"#003366\"/>\n",
          x + 6, y);
  label("robot");
  svg.Add("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4.3\" fill=\"#33cc33\" stroke=\"#003366\"/>\n",
          x + 6, y);
  label("robot carrying");
  for (int k = 0; k < 3; ++k) {
    svg.Add("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4.5\" fill=\"%s\" stroke=\"#802000\"/>\n",
            x + 6 + 11.0 * k, y, StrengthColour(0.15 + 0.425 * k).c_str());
  }
  x += 22;
  label("pheromone, weak to fresh");
  svg.Add(
      "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#1f77b4\" "
      "stroke-width=\"1.2\"/>\n",
      x - 6, y, x + 10, y);
  char trail[64];
  std::snprintf(trail, sizeof trail, "path, last %.0f s", trail_seconds);
  label(trail);
  // The scale bar: 1 m, or 2 m / 5 m on large arenas, at the right end.
  const double metres = arena_size > 30 ? 5.0 : arena_size > 10 ? 2.0 : 1.0;
  const double x1 = svg.X(arena_size / 2), x0 = x1 - svg.Len(metres);
  svg.Add(
      "<path d=\"M%.1f %.1f v-5 M%.1f %.1f H%.1f M%.1f %.1f v-5\" stroke=\"black\" "
      "stroke-width=\"1.5\" fill=\"none\"/>\n",
      x0, y + 4, x0, y + 4, x1, x1, y + 4);
  svg.Add("<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%.0f m</text>\n", (x0 + x1) / 2,
          y + 18, metres);
  svg.Add("</g>\n");
}

}  // namespace

std::string DrawArenaSvg(const ArenaScene& scene) {
  const double arena_size = scene.arena_size;
  Svg svg(arena_size);
  svg.Add(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
      "viewBox=\"0 0 %.0f %.0f\">\n",
      svg.Width(), svg.Height(), svg.Width(), svg.Height());
  svg.Add("<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n");
  svg.Add(
      "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"#f7f7f2\" "
      "stroke=\"black\" stroke-width=\"2\"/>\n",
      svg.X(-arena_size / 2), svg.Y(arena_size / 2), svg.Len(arena_size), svg.Len(arena_size));

  const std::vector<sim::Point>& nests = scene.nests;
  // Pheromone trails (drawing only: robots drive straight to the waypoint).
  svg.Add("<g id=\"pheromones\">\n");
  for (const sim::WaypointView& w : scene.waypoints) {
    const sim::Point nest = nests[static_cast<size_t>(w.nest)];
    const std::string colour = StrengthColour(w.strength);
    svg.Add(
        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
        "stroke-opacity=\"%.2f\" stroke-width=\"1.2\" stroke-dasharray=\"4 3\"/>\n",
        svg.X(nest.x), svg.Y(nest.y), svg.X(w.position.x), svg.Y(w.position.y), colour.c_str(),
        0.25 + 0.5 * w.strength);
    svg.Add(
        "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"5.5\" fill=\"%s\" stroke=\"#802000\" "
        "stroke-width=\"1.2\"/>\n",
        svg.X(w.position.x), svg.Y(w.position.y), colour.c_str());
  }
  svg.Add("</g>\n<g id=\"targets\" fill=\"black\">\n");
  for (const sim::Point& t : scene.targets) {
    svg.Add("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"1.6\"/>\n", svg.X(t.x), svg.Y(t.y));
  }
  svg.Add("</g>\n<g id=\"nests\">\n");
  for (const sim::Point& c : nests) {
    svg.Add(
        "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"#ff000022\" stroke=\"red\" "
        "stroke-width=\"2\"/>\n",
        svg.X(c.x), svg.Y(c.y), svg.Len(scene.nest_radius));
  }
  svg.Add("</g>\n<g id=\"paths\" fill=\"none\" stroke-width=\"1\">\n");
  // Each path in kTrailChunks pieces of equal time, fading with age.
  const int n = static_cast<int>(scene.robots.size());
  for (int i = 0; i < n && static_cast<size_t>(i) < scene.paths.size(); ++i) {
    const std::vector<sim::Point>& path = scene.paths[static_cast<size_t>(i)];
    const size_t points = path.size();
    for (int c = 0; c < kTrailChunks; ++c) {
      const size_t from = points * static_cast<size_t>(c) / kTrailChunks;
      const size_t to = std::min(points, points * static_cast<size_t>(c + 1) / kTrailChunks + 1);
      if (to <= from + 1 && !(points == 1 && c == kTrailChunks - 1)) continue;
      svg.Add("<polyline data-robot=\"%d\" stroke=\"%s\" stroke-opacity=\"%.2f\" points=\"", i,
              kPalette[i % kPaletteSize], 0.12 + 0.68 * (c + 1) / kTrailChunks);
      for (size_t k = from; k < std::max(to, from + 1) && k < points; ++k) {
        svg.Add("%.1f,%.1f ", svg.X(path[k].x), svg.Y(path[k].y));
      }
      svg.out() += "\"/>\n";
    }
  }
  svg.Add("</g>\n<g id=\"robots\">\n");
  for (const ArenaScene::Robot& r : scene.robots) {
    const double hx = r.position.x + 0.15 * std::cos(r.heading);
    const double hy = r.position.y + 0.15 * std::sin(r.heading);
    svg.Add("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"%s\" stroke=\"#003366\"/>\n",
            svg.X(r.position.x), svg.Y(r.position.y), std::max(2.5, svg.Len(0.085)),
            r.carrying ? "#33cc33" : "#3366ff");
    svg.Add(
        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#003366\" "
        "stroke-width=\"1.2\"/>\n",
        svg.X(r.position.x), svg.Y(r.position.y), svg.X(hx), svg.Y(hy));
  }
  svg.Add("</g>\n<text x=\"%.0f\" y=\"%.0f\" font-family=\"sans-serif\" font-size=\"14\">", kMargin,
          kMargin + kTitleBand - 8);
  svg.out() += Escape(scene.title);
  svg.Add(" — t = %.0f s, %d delivered, %zu targets left, %zu waypoints</text>\n", scene.seconds,
          scene.deliveries, scene.targets.size(), scene.waypoints.size());
  AddLegend(svg, arena_size, scene.trail_seconds);
  svg.out() += "</svg>\n";
  return svg.out();
}

std::string RenderArenaSvg(sim::World& world, double arena_size, double render_at_seconds,
                           const std::string& title, double trail_seconds) {
  const double dt = world.tick_seconds();
  const int64_t end_tick = std::min<int64_t>(
      world.total_ticks(), std::max<int64_t>(world.tick(), std::llround(render_at_seconds / dt)));
  const int64_t span = end_tick - world.tick();
  const int64_t every = std::max<int64_t>(std::llround(1.0 / dt), span / kMaxPathPoints + 1);

  const int n = world.robot_count();
  // Only the last trail_seconds are drawn: whole long trials are a tangle.
  const int64_t trail_from =
      std::max<int64_t>(world.tick(), end_tick - std::llround(trail_seconds / dt));
  ArenaScene scene;
  scene.paths.resize(static_cast<size_t>(n));
  auto record = [&] {
    if (world.tick() < trail_from) return;
    for (int i = 0; i < n; ++i) {
      scene.paths[static_cast<size_t>(i)].push_back(world.Robot(i).position);
    }
  };
  record();
  while (world.tick() < end_tick) {
    world.Step();
    if (world.tick() % every == 0 || world.tick() == trail_from || world.tick() == end_tick) {
      record();
    }
  }
  scene.arena_size = arena_size;
  scene.nests = world.Nests();
  scene.nest_radius = world.nest_radius();
  scene.targets = world.TargetsLeft();
  scene.waypoints = world.Waypoints();
  for (int i = 0; i < n; ++i) {
    const sim::RobotView r = world.Robot(i);
    scene.robots.push_back({r.position, r.heading, r.carrying});
  }
  scene.title = title;
  scene.seconds = world.seconds();
  scene.deliveries = world.Metrics().deliveries;
  scene.trail_seconds = trail_seconds;
  return DrawArenaSvg(scene);
}

ArenaScene TrajectoryScene(const sim::Trajectory& t, int64_t frame, const std::string& title,
                           double trail_seconds) {
  const size_t f = static_cast<size_t>(frame);
  const size_t robots = static_cast<size_t>(t.robots);
  const int64_t tick = t.frame_ticks[f];
  ArenaScene scene;
  scene.arena_size = t.arena_size;
  scene.nests = t.nests;
  scene.nest_radius = t.nest_radius;
  for (size_t k = 0; k < t.targets.size(); ++k) {
    if (t.target_taken_tick[k] < 0 || t.target_taken_tick[k] > tick) {
      scene.targets.push_back(t.targets[k]);
    }
  }
  for (int64_t w = t.waypoint_begin[f]; w < t.waypoint_begin[f + 1]; ++w) {
    const size_t i = static_cast<size_t>(w);
    scene.waypoints.push_back(
        {{t.waypoint_x[i], t.waypoint_y[i]}, t.waypoint_strength[i], t.waypoint_nest[i]});
  }
  // Paths over the last trail_seconds, from the frames, at most kMaxPathPoints.
  const int64_t trail_from = tick - std::llround(trail_seconds / t.tick_seconds);
  size_t first = f;
  while (first > 0 && t.frame_ticks[first - 1] >= trail_from) --first;
  const size_t stride = std::max<size_t>(1, (f - first) / kMaxPathPoints + 1);
  scene.paths.resize(robots);
  for (size_t k = first; k <= f; k += stride) {
    for (size_t r = 0; r < robots; ++r) {
      scene.paths[r].push_back({t.x[k * robots + r], t.y[k * robots + r]});
    }
    if (k + stride > f && k != f) k = f - stride;  // always end at the frame itself
  }
  for (size_t r = 0; r < robots; ++r) {
    const size_t i = f * robots + r;
    scene.robots.push_back({{t.x[i], t.y[i]}, t.heading[i], t.carrying[i] != 0});
  }
  scene.title = title;
  scene.seconds = static_cast<double>(tick) * t.tick_seconds;
  for (size_t k = 0; k < t.nests.size(); ++k) {
    scene.deliveries += t.nest_deliveries[f * t.nests.size() + k];
  }
  scene.trail_seconds = trail_seconds;
  return scene;
}

}  // namespace forage::worker
