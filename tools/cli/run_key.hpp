#pragma once
// The key of a bench run: everything the run's result depends on, as text (the
// program version, the world file and its triangles, detector, seed and the
// effective config as config.yaml holds it). The bench writes it to
// RUN/run_key.txt once the run is complete and reuses the run only while the key
// it would write now is the same; see README "explore bench".
#include "sim/config.hpp"
#include "sim/world.hpp"

#include <cstdint>
#include <string>

namespace explore::cli {

inline constexpr const char* kRunKeyFile = "run_key.txt";

// FNV-1a, 64 bits, as 16 hex digits: a stable short name for a text.
std::string fnv1a64Hex(const std::string& text);

// The key text: a first line "key HASH" (of the lines after it), then one
// "name: value" line per input and the config as YAML.
std::string runKeyText(const std::string& version, const World& world, const std::string& world_file_text,
                       const std::string& detector, std::uint64_t seed, const Config& config);

// The hash on the key text's first line ("" when there is none).
std::string runKeyHash(const std::string& key_text);

// "" when a run's recorded key equals `expected`; otherwise why not, in a few
// words naming the first input that differs, e.g. "episode.duration_s: 120 in
// the run, 150 now" or "no run_key.txt". A recorded key ends with the hash of the
// run's summary.json as it was keyed: a run redone outside bench (explore run
// --force into it) does not pass for the keyed one.
std::string runKeyMismatch(const std::string& run_dir, const std::string& expected);

// Writes RUN/run_key.txt for a run that is complete: `key` and its summary.json's hash.
void writeRunKey(const std::string& run_dir, const std::string& key);
// A key without the summary's hash (the Slurm job script copies only the key) gets it.
void stampRunKey(const std::string& run_dir);

}  // namespace explore::cli
