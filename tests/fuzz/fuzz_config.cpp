// Fuzz target: the config loader (applyConfigText + validateConfig). Bad input must
// end in a ConfigError; any other exception, a crash or a sanitizer report is a finding.
#include "sim/config.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  explore::Config config;
  try {
    explore::applyConfigText(config, text, "fuzz.yaml");
    explore::validateConfig(config, "fuzz.yaml");
    (void)explore::configToYaml(config);
  } catch (const explore::ConfigError&) {
  }
  return 0;
}
