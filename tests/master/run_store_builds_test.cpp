// A run continued by another build (resume --allow-other-build) says so: the
// store records each such build once, in order, and keeps it across opens.
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "../common/process_util.h"
#include "fake_evaluator.h"
#include "forage/master/store/run_store.h"

namespace forage::testing {
namespace {

TEST_CASE("a run store records the other builds that continued the run, once each, in order",
          "[master][store]") {
  TempDir tmp("other-builds");
  const std::string dir = tmp / "run";
  std::string error;
  {
    std::unique_ptr<master::RunStore> store = NewFakeStore(dir, "r", "robots: 4\n", 1);
    CHECK(store->info().other_builds.empty());
    // The run's own build is not "other".
    REQUIRE(store->RecordOtherBuild("test", &error));
    CHECK(store->info().other_builds.empty());
    REQUIRE(store->RecordOtherBuild("build-b", &error));
    REQUIRE(store->RecordOtherBuild("build-c", &error));
    REQUIRE(store->RecordOtherBuild("build-b", &error));
    CHECK(store->info().other_builds == std::vector<std::string>{"build-b", "build-c"});
  }
  std::unique_ptr<master::RunStore> reopened = master::RunStore::OpenReadOnly(dir, &error);
  INFO(error);
  REQUIRE(reopened);
  CHECK(reopened->info().other_builds == std::vector<std::string>{"build-b", "build-c"});
  CHECK(reopened->info().build_id == "test");
}

}  // namespace
}  // namespace forage::testing
