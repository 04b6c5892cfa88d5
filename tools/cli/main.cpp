// explore: the command-line front end of the simulator.
#include "sim/suggest.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/version.hpp"

#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace {

constexpr const char* kExitCodes =
    "Exit codes: 0 ok (a run that ended complete or timeout), 1 bad input or a run that ended in error, "
    "130 interrupted (SIGINT, Ctrl-C), 143 terminated (SIGTERM).";

std::vector<std::string> commandNames(const CLI::App& app) {
  std::vector<std::string> out;
  for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; })) out.push_back(s->get_name());
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += (s.empty() ? "" : ", ") + e;
  return s;
}

// The long option names of `cmd`, with their dashes (--world, --detector, ...).
std::vector<std::string> optionNames(const CLI::App& cmd) {
  std::vector<std::string> out;
  for (const CLI::Option* o : cmd.get_options())
    for (const std::string& l : o->get_lnames()) out.push_back("--" + l);
  return out;
}

// A parse error as one line, with a suggestion for a misspelled command or option.
std::string describe(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  std::string msg = e.what();
  const std::vector<CLI::App*> parsed = app.get_subcommands();
  if (parsed.empty()) {
    if (argc > 1 && argv[1][0] != '-') {
      const std::string word = argv[1];
      return "unknown command '" + word + "'" + explore::didYouMean(word, commandNames(app)) +
             "; the commands are " + join(commandNames(app)) + " (explore --help)";
    }
    return msg + "; the commands are " + join(commandNames(app)) + " (explore --help)";
  }
  const CLI::App& cmd = *parsed.front();
  for (const std::string& extra : cmd.remaining()) {
    if (extra.rfind("--", 0) != 0) continue;
    const std::string name = extra.substr(0, extra.find('='));
    const std::string hint = explore::didYouMean(name, optionNames(cmd));
    if (!hint.empty()) return "unknown option '" + name + "'" + hint + " (explore " + cmd.get_name() + " --help)";
  }
  return msg + " (explore " + cmd.get_name() + " --help)";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"explore - headless closed-loop exploration simulator (Ada-Detector vs DSVP)", "explore"};
  app.footer(kExitCodes);
  app.set_version_flag("--version", std::string("explore ") + explore::cli::programVersion());
  app.require_subcommand(1);
  int rc = 0;
  explore::cli::addWorlds(app, rc);
  explore::cli::addWorldInfo(app, rc);
  explore::cli::addRun(app, rc);
  explore::cli::addBench(app, rc);
  explore::cli::addTimelapse(app, rc);
  explore::cli::addReport(app, rc);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version: printed by CLI11, exit 0. Any other: bad input, exit 1.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "explore: error: " << describe(app, e, argc, argv) << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "explore: error: " << e.what() << "\n";
    return 1;
  }
  return rc;
}
