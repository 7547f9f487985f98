// World::Step() never allocates: every buffer is sized in World::Create().
// The test counts every allocation of this executable: through the
// sanitizer's allocation hook in an AddressSanitizer build (which owns
// operator new there), and by replacing the global operator new otherwise.
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "forage/sim_core/world.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// From the sanitizer runtime (sanitizer/allocator_interface.h, which GCC does
// not install).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void CountAllocation(const volatile void*, size_t) { ++g_allocations; }
void IgnoreFree(const volatile void*) {}
const int g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(CountAllocation, IgnoreFree);
}  // namespace
#else
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#endif

TEST_CASE("stepping a world allocates no memory", "[sim_core][allocation]") {
  forage::sim::TrialConfig config;
  config.algorithm = GENERATE(forage::sim::Algorithm::kCpfa, forage::sim::Algorithm::kMpfa);
  config.robots = 32;
  config.targets = 512;
  config.length_seconds = 300;
  forage::sim::Genome genome;
  genome.rlp = 0.5;  // lay often, so that the pheromone lists fill during the run
  std::string error;
  const forage::sim::Stepper stepper =
      GENERATE(forage::sim::Stepper::kFast, forage::sim::Stepper::kReference);
  auto world = forage::sim::World::Create(config, genome, 7, &error, stepper);
  REQUIRE(world);
#if defined(__SANITIZE_ADDRESS__)
  REQUIRE(g_hooks_installed != 0);
#endif
  const long before = g_allocations.load();
  CHECK(before > 0);  // the counter sees allocations (World::Create made some)
  world->RunToEnd();
  const long during = g_allocations.load() - before;
  CHECK(during == 0);
  CHECK(world->Metrics().deliveries > 0);  // the run did real work
  CHECK(!world->Waypoints().empty());
}
