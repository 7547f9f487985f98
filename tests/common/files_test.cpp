// Reading inputs and writing outputs (read_file.h, output_file.h): only
// regular files up to a cap are read; an output is written whole or not at
// all, never over one of the command's own inputs, and a bad path is refused
// before any work with the reason.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "forage/common/output_file.h"
#include "forage/common/read_file.h"
#include "process_util.h"

namespace forage {
namespace {

using Catch::Matchers::Contains;
using testing::TempDir;

TEST_CASE("an input file is read whole, and anything but a small regular file is refused",
          "[common][files]") {
  TempDir tmp("read-file");
  const std::string path = tmp / "config.textproto";
  testing::WriteFile(path, "robots: 4\n");
  std::string text, error;
  REQUIRE(ReadInputFile(path, &text, &error));
  CHECK(text == "robots: 4\n");

  CHECK_FALSE(ReadInputFile(tmp / "missing", &text, &error));
  CHECK_THAT(error, Contains("No such file"));
  CHECK_FALSE(ReadInputFile(tmp.path(), &text, &error));
  CHECK_THAT(error, Contains("directory"));
  CHECK_FALSE(ReadInputFile("/dev/zero", &text, &error));
  CHECK_FALSE(error.empty());
  testing::WriteFile(tmp / "big", std::string(2048, 'x'));
  CHECK_FALSE(ReadInputFile(tmp / "big", &text, &error, /*max_bytes=*/1024));
  CHECK_THAT(error, Contains("larger"));
  REQUIRE(ReadInputFile(tmp / "big", &text, &error, /*max_bytes=*/2048));
  CHECK(text.size() == 2048);
}

TEST_CASE("an output is written whole through a rename, and a failed write keeps the old file",
          "[common][files]") {
  TempDir tmp("write-file");
  const std::string path = tmp / "report.txt";
  std::string error;
  REQUIRE(WriteOutputFile(path, "first", &error));
  REQUIRE(WriteOutputFile(path, "second", &error));
  CHECK(testing::ReadFile(path) == "second");
  // Nothing but the file itself is left behind.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(tmp.path())) ++entries;
  CHECK(entries == 1);

  if (geteuid() != 0) {  // root writes anywhere
    REQUIRE(chmod(tmp.path().c_str(), 0555) == 0);
    CHECK_FALSE(WriteOutputFile(path, "third", &error));
    CHECK_THAT(error, Contains(path));
    REQUIRE(chmod(tmp.path().c_str(), 0755) == 0);
    CHECK(testing::ReadFile(path) == "second");
  }
  CHECK_FALSE(WriteOutputFile(tmp / "no-such-dir/out.txt", "x", &error));
  CHECK_THAT(error, Contains("no-such-dir"));
}

TEST_CASE("an output path is checked before any work: a directory, a missing folder or an input",
          "[common][files]") {
  TempDir tmp("output-path");
  const std::string input = tmp / "config.textproto";
  testing::WriteFile(input, "robots: 4\n");
  std::string error;
  CHECK(CheckOutputPath(tmp / "new.json", {input}, &error));
  CHECK_FALSE(CheckOutputPath(tmp.path(), {}, &error));
  CHECK_THAT(error, Contains("directory"));
  CHECK_FALSE(CheckOutputPath(tmp / "missing/out.json", {}, &error));
  CHECK_FALSE(CheckOutputPath(input, {input}, &error));
  CHECK_THAT(error, Contains(input));
  // A protected directory protects the files in it (a run directory's own files).
  const std::string run = tmp / "run";
  std::filesystem::create_directory(run);
  testing::WriteFile(run + "/best.json", "{}");
  CHECK_FALSE(CheckOutputPath(run + "/best.json", {run}, &error));
  CHECK(CheckOutputPath(tmp / "elsewhere.json", {run}, &error));
}

}  // namespace
}  // namespace forage
