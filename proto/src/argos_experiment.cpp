#include "forage/proto/argos_experiment.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include "forage/common/decimal.h"
#include "forage/proto/argos_element.h"

namespace forage::proto {

namespace {

// CPFA-ARGoS's build products, relative to its own directory (where ARGoS is
// started), as in its example experiments.
constexpr char kControllerLibrary[] = "build/source/CPFA/libCPFA_controller";
constexpr char kLoopFunctionsLibrary[] = "build/source/CPFA/libCPFA_loop_functions";
// Height of the walls, m (configs with model.walls only: CPFA-ARGoS's example
// experiment has none).
constexpr double kWallHeight = 0.5;

std::string Num(double v) { return common::ShortestDecimal(v); }

// A derived value (a unit conversion) to 6 significant digits, so that
// 1.14 rad/s does not come out as 7.9799999999999995 cm/s.
std::string Rounded(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

std::string Attr(const char* name, const std::string& value) {
  return std::string(" ") + name + "=\"" + value + "\"";
}
std::string Attr(const char* name, double value) { return Attr(name, Num(value)); }
std::string Attr(const char* name, int value) { return Attr(name, std::to_string(value)); }

// The robots that start at each nest: as balanced as forage's assignment, the
// extra ones at the first nests (forage shuffles which nests get them).
std::vector<int> RobotsPerNest(int robots, int nests) {
  std::vector<int> count(static_cast<size_t>(nests), robots / nests);
  for (int k = 0; k < robots % nests; ++k) ++count[static_cast<size_t>(k)];
  return count;
}

std::string Wall(const char* id, double x, double y, double size_x, double size_y,
                 const std::string& indent) {
  return indent + "<box id=\"" + id + "\" size=\"" + Num(size_x) + ", " + Num(size_y) + ", " +
         Num(kWallHeight) + "\" movable=\"false\">\n" + indent + "  <body position=\"" + Num(x) +
         ", " + Num(y) + ", 0\" orientation=\"0, 0, 0\"/>\n" + indent + "</box>\n";
}

}  // namespace

std::string XmlComment(const std::string& text) {
  std::string safe = text;
  for (size_t at; (at = safe.find("--")) != std::string::npos;) safe.replace(at, 2, "- -");
  if (!safe.empty() && safe.back() == '-') safe += ' ';  // nor end with "-" before "-->"
  return "<!-- " + safe + " -->";
}

int ArgosFoodDistribution(sim::TargetDistribution distribution) {
  switch (distribution) {
    case sim::TargetDistribution::kRandom:
      return 0;
    case sim::TargetDistribution::kClustered:
      return 1;
    case sim::TargetDistribution::kPartiallyClustered:
    case sim::TargetDistribution::kPowerLawCopies:  // both are power laws to CPFA-ARGoS
      return 2;
  }
  return 2;
}

uint32_t ArgosRandomSeed(uint64_t seed) {
  if (seed >= 1 && seed <= UINT32_MAX) return static_cast<uint32_t>(seed);
  return static_cast<uint32_t>(1 + seed % UINT32_MAX);
}

std::string CpfaArgosLoopFunctions(const sim::TrialConfig& setting,
                                   const double (&genes)[sim::kGenomeSize],
                                   const std::string& indent) {
  const sim::ModelConstants& m = setting.model;
  const int side = m.cluster_side;
  const int clusters = (setting.targets + side * side - 1) / (side * side);
  std::string out = indent + "<loop_functions library=\"" + kLoopFunctionsLibrary +
                    "\" label=\"CPFA_loop_functions\">\n";
  // The genome; CPFA-ARGoS reads PrintFinalScore without a default.
  out += indent + "  <CPFA" + ArgosGeneAttributes(genes) + Attr("PrintFinalScore", 1) + "/>\n";
  // Every attribute its Init reads without a default, and the multi-nest
  // form's NestRadius and NestPosition_i.
  const std::string more = "\n" + indent + std::string(11, ' ');  // under the first attribute
  // CPFA-ARGoS reads MaxSimTimeInSeconds as an unsigned integer, which stops at
  // a decimal point or an exponent ("1e+05" would be 1 s): whole seconds,
  // rounded up so that the framework's length ends the trial.
  const std::string whole_seconds =
      std::to_string(static_cast<long long>(std::ceil(setting.length_seconds)));
  out += indent + "  <settings" + Attr("MaxSimTimeInSeconds", whole_seconds) +
         Attr("MaxSimCounter", 1) + Attr("VariableFoodPlacement", 0) + Attr("OutputData", 0) +
         more + Attr("DrawDensityRate", 4) + Attr("DrawIDs", 0) + Attr("DrawTrails", 0) +
         Attr("DrawTargetRays", 0) + more +
         Attr("FoodDistribution", ArgosFoodDistribution(setting.distribution)) +
         Attr("FoodItemCount", setting.targets) + Attr("NumberOfClusters", clusters) +
         Attr("ClusterWidthX", side) + Attr("ClusterLengthY", side) + Attr("PowerRank", 4) + more +
         Attr("FoodRadius", m.target_radius) + Attr("NestRadius", sim::NestRadius(setting)) +
         Attr("NestElevation", 0.01);
  if (setting.algorithm == sim::Algorithm::kMpfa) {
    const std::vector<sim::Point> nests = sim::NestCentres(setting);
    for (size_t i = 0; i < nests.size(); ++i) {
      const std::string name = "NestPosition_" + std::to_string(i);
      out += more + Attr(name.c_str(), Num(nests[i].x) + ", " + Num(nests[i].y));
    }
  }
  out += "/>\n" + indent + "</loop_functions>\n";
  return out;
}

namespace {

// The wheel speed of a turn in place, cm/s, as the controller's
// RobotRotationSpeed: the ARGoS profiles turn at their own turn_wheel_speed
// (CPFA-ARGoS's 8 cm/s); SPEC's turn_rate (rad/s) is the foot-bot's wheel
// speed at half its wheel separation.
std::string RotationSpeedCmPerSecond(const sim::ModelConstants& m) {
  if (m.profile != sim::ModelProfile::kSpec) return Rounded(m.turn_wheel_speed * 100.0);
  return Rounded(m.turn_rate * kFootBotWheelSeparation / 2.0 * 100.0);
}

}  // namespace

std::string CpfaArgosExperiment(const sim::TrialConfig& setting,
                                const double (&genes)[sim::kGenomeSize], uint32_t random_seed,
                                const std::string& comment) {
  const sim::ModelConstants& m = setting.model;
  const double w = m.arena_size;
  std::string out = "<?xml version=\"1.0\"?>\n" + XmlComment(comment) + "\n<argos-configuration>\n";
  out += "  <framework>\n    <system threads=\"0\"/>\n    <experiment" +
         Attr("length", setting.length_seconds) + Attr("ticks_per_second", m.ticks_per_second) +
         Attr("random_seed", std::to_string(random_seed)) + "/>\n  </framework>\n";

  out += std::string("  <controllers>\n    <CPFA_controller id=\"CPFA\" library=\"") +
         kControllerLibrary +
         "\">\n"
         "      <actuators>\n"
         "        <differential_steering implementation=\"default\"/>\n"
         "      </actuators>\n"
         "      <sensors>\n"
         "        <footbot_proximity implementation=\"default\" show_rays=\"false\"/>\n"
         "        <positioning implementation=\"default\"/>\n"
         "        <footbot_motor_ground implementation=\"rot_z_only\"/>\n"
         "      </sensors>\n"
         "      <params>\n";
  // Speeds in cm/s as the controller reads them; angles in radians.
  const std::string more = "\n" + std::string(17, ' ');  // under the first attribute
  out += "        <settings" + Attr("TargetDistanceTolerance", m.arrival_tolerance) +
         Attr("TargetAngleTolerance", m.heading_tolerance) + more +
         Attr("FoodDistanceTolerance", m.detection_radius) +
         Attr("NestDistanceTolerance", m.arrival_tolerance) +
         Attr("NestAngleTolerance", m.heading_tolerance) + more +
         Attr("SearchStepSize", m.search_step) +
         Attr("RobotForwardSpeed", m.forward_speed * 100.0) +
         Attr("RobotRotationSpeed", RotationSpeedCmPerSecond(m)) + more +
         Attr("DestinationNoiseStdev", 0) + Attr("PositionNoiseStdev", 0) +
         Attr("ResultsDirectoryPath", std::string("results/")) + "/>\n";
  out += "      </params>\n    </CPFA_controller>\n  </controllers>\n";

  out += CpfaArgosLoopFunctions(setting, genes, "  ");

  out += "  <arena size=\"" + Num(w) + ", " + Num(w) + ", 1\" center=\"0, 0, 0.5\">\n";
  out += "    <floor id=\"floor\" source=\"loop_functions\" pixels_per_meter=\"10\"/>\n";
  if (m.walls) {
    // Inner faces model.wall_inset inside the border, as forage has them.
    const double thickness = m.wall_inset;
    const double edge = w / 2.0 - thickness / 2.0;
    out += Wall("wall_north", 0, edge, w, thickness, "    ");
    out += Wall("wall_south", 0, -edge, w, thickness, "    ");
    out += Wall("wall_east", edge, 0, thickness, w, "    ");
    out += Wall("wall_west", -edge, 0, thickness, w, "    ");
  }
  // Each nest's robots on a square grid of start_spacing around its centre,
  // with uniformly random headings, as forage starts them.
  const std::vector<sim::Point> nests = sim::NestCentres(setting);
  const std::vector<int> per_nest = RobotsPerNest(setting.robots, static_cast<int>(nests.size()));
  for (size_t k = 0; k < nests.size(); ++k) {
    const int count = per_nest[k];
    if (count == 0) continue;
    const int grid = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
    const double s = m.start_spacing;
    out += "    <distribute>\n      <position method=\"grid\" center=\"" + Num(nests[k].x) + ", " +
           Num(nests[k].y) + ", 0\" distances=\"" + Num(s) + ", " + Num(s) + ", 0\" layout=\"" +
           std::to_string(grid) + ", " + std::to_string(grid) + ", 1\"/>\n";
    out += "      <orientation method=\"uniform\" min=\"0, 0, 0\" max=\"360, 0, 0\"/>\n";
    out += "      <entity quantity=\"" + std::to_string(count) + "\" max_trials=\"100\">\n";
    out += "        <foot-bot id=\"CPFA_" + std::to_string(k) +
           "_\"><controller config=\"CPFA\"/></foot-bot>\n";
    out += "      </entity>\n    </distribute>\n";
  }
  out += "  </arena>\n";
  out += "  <physics_engines>\n    <dynamics2d id=\"dyn2d\"/>\n  </physics_engines>\n";
  out += "  <media/>\n";
  out += "</argos-configuration>\n";
  return out;
}

}  // namespace forage::proto
