#pragma once
// Each subcommand of `explore` registers itself on the app; its callback stores
// the process exit code in `rc`. Errors are reported as one line on stderr.
#include <CLI/CLI.hpp>

namespace explore::cli {

void addWorlds(CLI::App& app, int& rc);
void addWorldInfo(CLI::App& app, int& rc);
void addRun(CLI::App& app, int& rc);
void addBench(CLI::App& app, int& rc);
void addTimelapse(CLI::App& app, int& rc);
void addReport(CLI::App& app, int& rc);

}  // namespace explore::cli
