// Fuzz target: the --set parser. Each line of the input is one `section.key=value`;
// bad input must end in a ConfigError.
#include "sim/config.hpp"

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream lines(std::string(reinterpret_cast<const char*>(data), size));
  explore::Config config;
  try {
    for (std::string line; std::getline(lines, line);) explore::applyConfigSet(config, line);
    explore::validateConfig(config, "config (with --set)");
  } catch (const explore::ConfigError&) {
  }
  return 0;
}
