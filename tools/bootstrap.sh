#!/usr/bin/env bash
# Shared by tools/explore and tools/test: install missing Debian packages,
# configure build/ once, then build incrementally. Sourced, not executed.
set -euo pipefail

EXPLORE_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
EXPLORE_BUILD="${EXPLORE_BUILD_DIR:-$EXPLORE_ROOT/build}"

# Debian 12 package names. Keep in sync with find_package() calls in CMakeLists.txt.
EXPLORE_PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev liboctomap-dev octomap-tools libembree-dev libbullet-dev
  libyaml-cpp-dev nlohmann-json3-dev libosmesa6-dev libnanoflann-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev libstb-dev libassimp-dev zlib1g-dev
  python3 python3-matplotlib python3-numpy ffmpeg
)
# Installed by tools/test only: the browser of the report.browser test (skipped without it).
EXPLORE_TEST_PACKAGES=(chromium)

explore_log() { echo "[explore] $*" >&2; }

explore_install_deps() {
  local missing=()
  for p in "${EXPLORE_PACKAGES[@]}"; do
    # dpkg-query status is "install ok installed" only for installed packages.
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  explore_log "installing Debian packages: ${missing[*]}"
  local sudo=()
  [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update -q >&2
  "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
}

explore_build() {
  # Configure only when there is no cache yet; ninja/cmake rebuild only what changed.
  if [ ! -f "$EXPLORE_BUILD/CMakeCache.txt" ]; then
    explore_log "configuring $EXPLORE_BUILD (the first build takes a few minutes)"
    cmake -S "$EXPLORE_ROOT" -B "$EXPLORE_BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release ${EXPLORE_CMAKE_ARGS:-} >&2
  fi
  local jobs log
  jobs="${EXPLORE_JOBS:-$(nproc)}"
  log="$EXPLORE_BUILD/last-build.log"
  # Quiet when up to date; the full log is shown only when the build fails.
  if ! cmake --build "$EXPLORE_BUILD" --parallel "$jobs" "$@" > "$log" 2>&1; then
    cat "$log" >&2
    explore_log "build failed (log: $log)"
    return 1
  fi
  if ! grep -q "no work to do" "$log"; then
    explore_log "built $EXPLORE_BUILD ($(grep -c '^\[' "$log" || true) steps)"
  fi
}
