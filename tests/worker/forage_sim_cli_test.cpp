// forage-sim as a user meets it: the real binary on a tiny config. Its JSON
// report is consistent with itself and independent of the thread count, its
// picture shows what the trial holds at the chosen moment, bench prints its
// figures, and bad input is refused with exit code 2 and a message naming it.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <catch2/catch.hpp>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "../common/process_util.h"
#include "forage/proto/protocol.h"

namespace forage::testing {
namespace {

const std::string kConfig = SourcePath("tests/data/tiny_evolution.textproto");  // 8 robots, 32
constexpr int kRobots = 8;                                                      // targets, 4
constexpr int kTargets = 32;                                                    // nests, 180 s
constexpr int kNests = 4;

// Runs forage-sim to its end; its output is captured in a directory of its own
// (so that tests running in parallel never share a log file).
RunOutput ForageSim(std::vector<std::string> args) {
  args.insert(args.begin(), BinaryPath("forage-sim"));
  const TempDir logs("forage-sim-logs");
  return RunCommand(args, logs / "forage-sim");
}

google::protobuf::Struct ParseJson(const std::string& json) {
  google::protobuf::Struct parsed;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &parsed);
  INFO(status.ToString());
  REQUIRE(status.ok());
  return parsed;
}

const google::protobuf::Value& Field(const google::protobuf::Struct& s, const std::string& name) {
  INFO("field " << name);
  REQUIRE(s.fields().count(name) == 1);
  return s.fields().at(name);
}

double SumOf(const google::protobuf::ListValue& list) {
  double sum = 0.0;
  for (const auto& v : list.values()) sum += v.number_value();
  return sum;
}

// The <g id="NAME"> ... </g> group of an SVG.
std::string SvgGroup(const std::string& svg, const std::string& name) {
  const std::string open = "<g id=\"" + name + "\"";
  const size_t begin = svg.find(open);
  REQUIRE(begin != std::string::npos);
  const size_t end = svg.find("</g>", begin);
  REQUIRE(end != std::string::npos);
  return svg.substr(begin, end - begin);
}

TEST_CASE("forage-sim run --json gives the same bytes on 1 thread and on 4 threads") {
  const RunOutput one = ForageSim({"run", kConfig, "--trials", "6", "--threads", "1", "--json"});
  const RunOutput four = ForageSim({"run", kConfig, "--trials", "6", "--threads", "4", "--json"});
  INFO(one.Describe() << four.Describe());
  REQUIRE(one.code() == 0);
  REQUIRE(four.code() == 0);
  CHECK(one.out == four.out);
}

TEST_CASE("forage-sim run --json reports trials whose totals agree with their parts") {
  const RunOutput run = ForageSim({"run", kConfig, "--trials", "5", "--json"});
  INFO(run.Describe());
  REQUIRE(run.code() == 0);
  const google::protobuf::Struct report = ParseJson(run.out);
  CHECK(Field(report, "algorithm").string_value() == "MPFA");
  const auto& trials = Field(report, "trials").list_value().values();
  REQUIRE(trials.size() == 5);

  std::vector<std::string> seeds;  // 64-bit, so JSON strings
  double delivery_sum = 0.0;
  for (const auto& t : trials) {
    const google::protobuf::Struct& trial = t.struct_value();
    const double deliveries = Field(trial, "deliveries").number_value();
    delivery_sum += deliveries;
    CHECK(deliveries <= Field(trial, "pickups").number_value());
    CHECK(deliveries > 0);  // the default genome forages on this config
    const auto& per_nest = Field(trial, "deliveries_per_nest").list_value();
    CHECK(per_nest.values_size() == kNests);
    CHECK(SumOf(per_nest) == deliveries);
    CHECK(SumOf(Field(trial, "deliveries_per_minute").list_value()) == deliveries);
    const auto& robots = Field(trial, "robots").list_value().values();
    REQUIRE(robots.size() == kRobots);
    double robot_deliveries = 0.0;
    for (const auto& r : robots)
      robot_deliveries += Field(r.struct_value(), "deliveries").number_value();
    CHECK(robot_deliveries == deliveries);
    // The paper's rate: targets per robot per minute of a 3-minute trial.
    CHECK(Field(trial, "foraging_rate").number_value() ==
          Approx(deliveries / kRobots / 3.0).epsilon(1e-12));
    seeds.push_back(Field(trial, "seed").string_value());
    CHECK(std::to_string(std::stoull(seeds.back())) == seeds.back());
  }
  CHECK(std::set<std::string>(seeds.begin(), seeds.end()).size() == seeds.size());
  CHECK(Field(report, "schema").string_value() == "forage.sim-run/1");
  CHECK(Field(report, "build_id").string_value() == proto::BuildId());
  CHECK(Field(Field(report, "setting").struct_value(), "robots").number_value() == kRobots);
  CHECK(Field(Field(report, "genome").struct_value(), "pss").number_value() > 0);

  const google::protobuf::Struct& deliveries =
      Field(Field(report, "summary").struct_value(), "deliveries").struct_value();
  CHECK(Field(deliveries, "n").number_value() == 5);
  CHECK(Field(deliveries, "mean").number_value() == Approx(delivery_sum / 5).epsilon(1e-12));
}

TEST_CASE("forage-sim run with another --seed gives other trials, and --out writes the report") {
  TempDir dir("forage-sim-cli");
  const std::string out_file = dir.path() + "/report.txt";
  const RunOutput first = ForageSim({"run", kConfig, "--trials", "3", "--seed", "11"});
  const RunOutput again =
      ForageSim({"run", kConfig, "--trials", "3", "--seed", "11", "--out", out_file});
  const RunOutput other = ForageSim({"run", kConfig, "--trials", "3", "--seed", "12"});
  INFO(first.Describe() << again.Describe() << other.Describe());
  REQUIRE(first.code() == 0);
  REQUIRE(again.code() == 0);
  REQUIRE(other.code() == 0);
  CHECK(first.out.find("mean ± sd over trials:") != std::string::npos);
  CHECK(first.out.find("foraging_rate") != std::string::npos);
  CHECK(again.out.empty());
  CHECK(ReadFile(out_file) == first.out);
  // The first line names the seed; the trial rows must differ too.
  const auto after_header = [](const std::string& s) { return s.substr(s.find("trial ")); };
  CHECK(after_header(first.out) != after_header(other.out));
}

TEST_CASE("forage-sim --render draws every robot, nest and target at the start of a trial") {
  TempDir dir("forage-sim-render");
  const std::string svg_file = dir.path() + "/start.svg";
  const RunOutput run =
      ForageSim({"run", kConfig, "--trials", "1", "--render", svg_file, "--render-at", "0"});
  INFO(run.Describe());
  REQUIRE(run.code() == 0);
  const std::string svg = ReadFile(svg_file);
  REQUIRE(svg.rfind("<svg ", 0) == 0);
  CHECK(svg.find("</svg>") != std::string::npos);
  CHECK(CountOccurrences(SvgGroup(svg, "robots"), "<circle") == kRobots);
  CHECK(CountOccurrences(SvgGroup(svg, "nests"), "<circle") == kNests);
  CHECK(CountOccurrences(SvgGroup(svg, "targets"), "<circle") == kTargets);
  CHECK(CountOccurrences(SvgGroup(svg, "pheromones"), "<circle") == 0);
  CHECK(svg.find("t = 0 s, 0 delivered, 32 targets left, 0 waypoints") != std::string::npos);
}

TEST_CASE("forage-sim --render at the end of trial 0 shows what that trial's report counts") {
  TempDir dir("forage-sim-render");
  const std::string svg_file = dir.path() + "/end.svg";
  const RunOutput run =
      ForageSim({"run", kConfig, "--trials", "1", "--json", "--render", svg_file});
  INFO(run.Describe());
  REQUIRE(run.code() == 0);
  const google::protobuf::Struct report = ParseJson(run.out);
  const google::protobuf::Struct& trial =
      Field(report, "trials").list_value().values(0).struct_value();
  const int deliveries = static_cast<int>(Field(trial, "deliveries").number_value());
  const int pickups = static_cast<int>(Field(trial, "pickups").number_value());
  const std::string svg = ReadFile(svg_file);
  CHECK(CountOccurrences(SvgGroup(svg, "targets"), "<circle") == kTargets - pickups);
  const std::string title = "t = 180 s, " + std::to_string(deliveries) + " delivered, " +
                            std::to_string(kTargets - pickups) + " targets left";
  INFO(title);
  CHECK(svg.find(title) != std::string::npos);
  // Robots that carry a target are drawn green, the others blue.
  const std::string robots = SvgGroup(svg, "robots");
  CHECK(CountOccurrences(robots, "#33cc33") + CountOccurrences(robots, "#3366ff") == kRobots);
  CHECK(CountOccurrences(robots, "#33cc33") == pickups - deliveries);
}

TEST_CASE("forage-sim --render draws one path per robot and shades waypoints by strength",
          "[worker][forage-sim]") {
  TempDir dir("forage-sim-render");
  const std::string svg_file = dir.path() + "/demo.svg";
  const std::string demo = SourcePath("configs/demo.textproto");  // 16 robots, 10 min
  const RunOutput run = ForageSim({"run", demo, "--trials", "1", "--render", svg_file});
  INFO(run.Describe());
  REQUIRE(run.code() == 0);
  const std::string svg = ReadFile(svg_file);
  const std::string paths = SvgGroup(svg, "paths");
  // Each robot's recent path, drawn in pieces that fade with age.
  std::set<std::string> robots_with_paths;
  const std::regex robot_re(R"re(<polyline data-robot="(\d+)")re");
  for (auto it = std::sregex_iterator(paths.begin(), paths.end(), robot_re);
       it != std::sregex_iterator(); ++it) {
    robots_with_paths.insert((*it)[1]);
  }
  CHECK(robots_with_paths.size() == 16);
  CHECK(CountOccurrences(paths, "<polyline") > 16);
  // Every piece has points.
  CHECK(CountOccurrences(paths, "points=\"\"") == 0);
  // A legend and a scale bar in metres.
  const std::string legend = SvgGroup(svg, "legend");
  for (const char* item : {"nest", "target", "robot carrying", "pheromone", "path, last 120 s"}) {
    CHECK(legend.find(item) != std::string::npos);
  }
  CHECK(std::regex_search(legend, std::regex(R"(>\d+ m</text>)")));
  std::smatch m;
  REQUIRE(std::regex_search(svg, m, std::regex(R"(, (\d+) waypoints</text>)")));
  const int waypoints = std::stoi(m[1]);
  REQUIRE(waypoints >= 2);  // the demo genome lays pheromone
  const std::string pheromones = SvgGroup(svg, "pheromones");
  CHECK(CountOccurrences(pheromones, "<circle") == waypoints);
  CHECK(CountOccurrences(pheromones, "<line") == waypoints);
  // Waypoints laid at different times have different strengths, so colours.
  std::set<std::string> fills;
  const std::regex fill_re(R"re(<circle [^>]*fill="(#[0-9a-f]{6})")re");
  for (auto it = std::sregex_iterator(pheromones.begin(), pheromones.end(), fill_re);
       it != std::sregex_iterator(); ++it) {
    fills.insert((*it)[1]);
  }
  CHECK(fills.size() >= 2);
}

TEST_CASE("forage-sim --render writes PNG or PDF by the file's extension and refuses others",
          "[worker][forage-sim]") {
  TempDir dir("forage-sim-render");
  const std::string png = dir.path() + "/a.png", pdf = dir.path() + "/a.PDF";
  for (const std::string& file : {png, pdf}) {
    const RunOutput run = ForageSim({"run", kConfig, "--trials", "1", "--render", file});
    INFO(run.Describe());
    REQUIRE(run.code() == 0);
  }
  CHECK(ReadFile(png).rfind("\x89PNG\r\n\x1a\n", 0) == 0);
  CHECK(ReadFile(pdf).rfind("%PDF", 0) == 0);
  const std::string jpg = dir.path() + "/a.jpg";
  const RunOutput refused = ForageSim({"run", kConfig, "--trials", "1", "--render", jpg});
  CHECK(refused.code() == 2);
  CHECK(refused.err.find("must be .svg, .png or .pdf") != std::string::npos);
  CHECK_FALSE(FileExists(jpg));
  CHECK(refused.out.empty());  // refused before any trial ran
}

TEST_CASE("forage-sim bench prints robot-ticks per second, trials per second and peak memory") {
  const RunOutput run = ForageSim({"bench", kConfig, "--trials", "2"});
  INFO(run.Describe());
  REQUIRE(run.code() == 0);
  std::smatch m;
  REQUIRE(std::regex_search(run.out, m, std::regex(R"(robot-ticks per second: ([0-9.e+]+))")));
  CHECK(std::stod(m[1].str()) > 0);
  CHECK(std::regex_search(run.out, std::regex(R"(trials per second: [0-9.]+)")));
  CHECK(std::regex_search(run.out, std::regex(R"(peak memory: [0-9.]+ MB \(process\))")));
  CHECK(run.out.find("2 trials on 1 thread") != std::string::npos);
}

TEST_CASE("forage-sim refuses bad input with exit code 2 and a message naming it") {
  TempDir dir("forage-sim-bad");
  const std::string genome = dir.path() + "/genome.textproto";
  WriteFile(genome, "pss: 1.5\nprn: 0.01\nusv: 0.1\nrisd: 0.1\nrsf: 1\nrlp: 1\nrpd: 0.1\n");
  const std::string missing = dir.path() + "/missing.textproto";
  const std::string render = dir.path() + "/never.svg";
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"frobnicate"}, "unknown command 'frobnicate'"},
      {{"rnu", kConfig}, "unknown command 'rnu' (did you mean 'run'?)"},
      {{"run"}, "CONFIG is required"},
      {{"run", kConfig, "--bogus", "1"}, "unknown flag --bogus"},
      {{"run", kConfig, "--trails", "1"}, "unknown flag --trails (did you mean --trials?)"},
      {{"run", kConfig, "--trials", "0"}, "--trials: Value 0 not in range 1 to 100000"},
      {{"run", kConfig, "--trials", "many"}, "--trials"},
      {{"run", kConfig, "--threads", "-1"}, "--threads: Value -1 not in range"},
      {{"run", kConfig, "--render", render, "--render-at", "-1"}, "--render-at: Value -1"},
      {{"run", kConfig, "--render", render, "--render-at", "1e19"}, "--render-at: Value 1e19"},
      {{"run", kConfig, "--set", "robots"}, "--set robots: expected FIELD=VALUE"},
      {{"run", kConfig, "--set", "robotz=3"}, "--set robotz=3: field 'robotz': no such field"},
      {{"run", kConfig, "--set", "robots=many"}, "--set robots=many: field 'robots': cannot read"},
      {{"run", kConfig, "--set", "robots=0"}, "--set robots=0: field 'robots': must be at least 1"},
      {{"run", kConfig, "--set", "robots=3 targets: 5"}, "sets more than this field"},
      {{"run", kConfig, "--set", "length_seconds=0.01"}, "is less than one tick"},
      {{"run", kConfig, "--render-at", "10"}, "--render-at needs --render FILE"},
      {{"run", kConfig, "--render", render, "--render-at", "1000", "--set", "length_seconds=180"},
       "--render-at 1000 is beyond the end of the trial (180 s)"},
      {{"run", kConfig, "--set", "algorithm=FOO"}, "'FOO' is not one of CPFA, MPFA"},
      {{"run", kConfig, "--trials", "abc"}, "'abc' is not an unsigned decimal integer"},
      {{"run", kConfig, "--trials", "200000"}, "--trials: Value 200000 not in range 1 to 100000"},
      {{"run", kConfig, "--set", "ga.population=4 generations: 0"}, "sets more than this field"},
      {{"run", missing}, missing + ": cannot open"},
      {{"run", kConfig, "--genome", genome}, genome + ":1:1: field 'pss': must be within [0, 1]"},
      {{"bench", kConfig, "--trials", "0"}, "--trials: Value 0 not in range"},
  };
  for (const Case& c : cases) {
    const RunOutput run = ForageSim(c.args);
    INFO(run.Describe());
    CHECK(run.code() == 2);
    CHECK(run.err.find(c.message) != std::string::npos);
    CHECK(run.out.empty());
  }
  CHECK_FALSE(FileExists(render));
}

TEST_CASE("forage-sim names an endless trial length once, without a message-size estimate") {
  for (const std::string length : {"inf", "1e300"}) {
    const RunOutput run = ForageSim({"run", kConfig, "--set", "length_seconds=" + length});
    INFO(run.Describe());
    CHECK(run.code() == 2);
    CHECK(run.err.find("field 'length_seconds'") != std::string::npos);
    // The estimate of a result's size is meaningless here (it used to print
    // -9223372036854775808 MiB, a double out of int64_t's range).
    CHECK(run.err.find("MiB") == std::string::npos);
  }
}

TEST_CASE("forage-sim refuses an output that would replace an input, before any trial runs") {
  TempDir dir("forage-sim-outputs");
  const std::string config = dir / "config.textproto";
  const std::string genome = dir / "genome.textproto";
  const std::string config_text = ReadFile(kConfig);
  const std::string genome_text =
      "pss: 0.5\nprn: 0.01\nusv: 0.1\nrisd: 0.1\nrsf: 1\nrlp: 1\nrpd: 0.1\n";
  // A config may have any name, even a picture's.
  const std::string config_svg = dir / "config.svg";
  WriteFile(config, config_text);
  WriteFile(config_svg, config_text);
  WriteFile(genome, genome_text);
  const std::string report = dir / "report.txt";
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"run", config, "--out", config}, "--out " + config + " would replace " + config},
      {{"run", config, "--genome", genome, "--out", genome}, "would replace " + genome},
      {{"run", config, "--render", config + ".svg", "--out", config + ".svg"}, "same file"},
      {{"run", config_svg, "--render", config_svg}, "--render " + config_svg + " would replace"},
      {{"run", config, "--out", dir / "no-such-dir/report.txt"}, "does not exist"},
      {{"run", config, "--out", dir.path()}, "is a directory"},
      {{"compare", config, "--genome", genome, "--genome", genome, "--out", genome},
       "would replace " + genome},
  };
  for (const Case& c : cases) {
    const RunOutput run = ForageSim(c.args);
    INFO(run.Describe());
    CHECK(run.code() == 2);
    CHECK(run.err.find(c.message) != std::string::npos);
    // Refused before the trials: nothing ran, so nothing was reported.
    CHECK(run.err.find("trial") == std::string::npos);
    CHECK(run.out.empty());
  }
  CHECK(ReadFile(config) == config_text);
  CHECK(ReadFile(genome) == genome_text);
  CHECK(ReadFile(config_svg) == config_text);
  CHECK_FALSE(FileExists(config + ".svg"));

  // A good --out is written whole, and no temporary file is left beside it.
  const RunOutput good = ForageSim({"run", config, "--trials", "1", "--out", report});
  INFO(good.Describe());
  REQUIRE(good.code() == 0);
  CHECK(ReadFile(report).find("deliveries") != std::string::npos);
  // One trial has a mean but no sd.
  CHECK(ReadFile(report).find("mean of the one trial:") != std::string::npos);
  CHECK(ReadFile(report).find("±") == std::string::npos);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    (void)entry;
    ++files;
  }
  CHECK(files == 4);  // the two configs, the genome and the report
}

}  // namespace
}  // namespace forage::testing
