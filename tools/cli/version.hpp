#pragma once
// The program's version: the project version plus git's commit (and a hash of
// uncommitted changes), found at build time by tools/version.cmake.

namespace explore::cli {

const char* programVersion();

}  // namespace explore::cli
