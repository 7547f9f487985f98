// World::Step() never allocates: every buffer is sized in World::Create().
// The global operator new of this test executable counts allocations.
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "forage/sim_core/world.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

TEST_CASE("stepping a world allocates no memory", "[sim_core][allocation]") {
  forage::sim::TrialConfig config;
  config.algorithm = GENERATE(forage::sim::Algorithm::kCpfa, forage::sim::Algorithm::kMpfa);
  config.robots = 32;
  config.targets = 512;
  config.length_seconds = 300;
  forage::sim::Genome genome;
  genome.rlp = 0.5;  // lay often, so that the pheromone lists fill during the run
  std::string error;
  auto world = forage::sim::World::Create(config, genome, 7, &error);
  REQUIRE(world);
  const long before = g_allocations.load();
  world->RunToEnd();
  const long during = g_allocations.load() - before;
  CHECK(during == 0);
  CHECK(world->Metrics().deliveries > 0);  // the run did real work
  CHECK(!world->Waypoints().empty());
}
