// explore: the command-line front end of the simulator.
#include "tools/cli/commands.hpp"

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"explore - headless closed-loop exploration simulator (Ada-Detector vs DSVP)"};
  app.require_subcommand(1);
  int rc = 0;
  explore::cli::addWorldInfo(app, rc);
  explore::cli::addRun(app, rc);
  explore::cli::addBench(app, rc);
  explore::cli::addTimelapse(app, rc);
  explore::cli::addReport(app, rc);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "explore: error: " << e.what() << "\n";
    return 1;
  }
  return rc;
}
