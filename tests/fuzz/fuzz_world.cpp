// Fuzz target: the world loader (parseWorld: YAML, tessellation, mesh files through
// Assimp, start placement, ground truth). Relative mesh files resolve in the world
// corpus directory, which holds a few small ones. Bad input must end in a
// WorldError; anything else is a finding.
#include "sim/world.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

#ifndef EXPLORE_FUZZ_WORLD_DIR
#error "EXPLORE_FUZZ_WORLD_DIR: the world corpus directory (for relative mesh files)"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // A tenth of the default sizes, so that an input costs milliseconds, not seconds;
  // the checks are the same code.
  explore::Limits limits;
  limits.max_world_extent_m /= 10;
  limits.max_item_triangles /= 10;
  limits.max_total_triangles /= 10;
  limits.max_ground_truth_cells /= 100;
  limits.max_explored_cells /= 100;
  try {
    const explore::World w = explore::parseWorld(text, EXPLORE_FUZZ_WORLD_DIR "/fuzz.yaml", limits);
    (void)explore::groundTruthSurfaceVolume(w);
  } catch (const explore::WorldError&) {
  }
  return 0;
}
