#!/usr/bin/env bash
# CTest report.browser: `explore report` of a bench (2 runs with their final
# snapshots) and of a run (snapshots every 5 s and its time-lapse), then each page
# in headless Chromium: it loads without console messages, and every image, plot
# and video in it is there and not empty (check.js, inserted into a copy).
#   test_report.sh EXPLORE WORKDIR
# Exits 77 (CTest's SKIP_RETURN_CODE) when chromium is not installed, after the
# checks that need no browser.
set -euo pipefail

EXPLORE=${1:?usage: $0 EXPLORE WORKDIR}
WORK=${2:?usage: $0 EXPLORE WORKDIR}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

rm -rf "$WORK"
mkdir -p "$WORK"
"$EXPLORE" bench --worlds corridor --detectors ada,dsvp --seeds 1 --duration 20 --jobs 2 --no-plots \
  --out "$WORK/bench" > "$WORK/bench.log" 2>&1 || { cat "$WORK/bench.log"; fail "explore bench failed"; }
"$EXPLORE" run --world corridor --detector ada --duration 20 --snapshot-every 5 --quiet --out "$WORK/run"
videos=0
if command -v ffmpeg > /dev/null; then
  "$EXPLORE" timelapse "$WORK/run" > /dev/null
  videos=1
else
  echo "note: no ffmpeg, so no time-lapse in the run's report"
fi

"$EXPLORE" report "$WORK/bench" | tee "$WORK/report-bench.log"
grep -qF "report: $WORK/bench/report.html (2 runs, 2 plots, 4 snapshots, 0 time-lapses)" "$WORK/report-bench.log" ||
  fail "unexpected report line"
"$EXPLORE" report "$WORK/run" --out "$WORK/run-report.html"

# Bad input: one error line and exit 1.
set +e
msg=$("$EXPLORE" report "$WORK/bench/logs" 2>&1)
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "report of a directory without runs: exit $rc"
[ "$msg" = "explore: error: report: $WORK/bench/logs is neither a bench directory (with runs/) nor a run directory (with summary.json)" ] ||
  fail "report of a directory without runs said: $msg"

for page in "$WORK/bench/report.html" "$WORK/run-report.html"; do
  # Self-contained: every src and href is a data: URI or a link within the page.
  if grep -oE '(src|href)="[^"]*"' "$page" | grep -vE '^(src|href)="(data:|#)' | grep .; then
    fail "$page refers to files or the network"
  fi
  for text in "<h2 id=\"tables\">" "Fig. 4" "config.yaml (the effective config"; do
    grep -qF "$text" "$page" || fail "$page lacks '$text'"
  done
done
grep -qF "<th>paper DSVP</th>" "$WORK/bench/report.html" || fail "the bench report lacks the Table I comparison"
grep -qF "<td>corridor</td><td>dsvp</td><td>1</td>" "$WORK/bench/report.html" || fail "the bench report lacks table.md's rows"

CHROMIUM=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$CHROMIUM" ]; then
  echo "SKIP: report.browser needs Debian's chromium (tools/test installs it; it could not here). The report itself was checked without a browser."
  exit 77
fi

# PAGE EXPECTED: opens a copy with check.js in headless Chromium, compares check.js's line.
check() {
  local page=$1 expected=$2 copy profile dom
  copy="${page%.html}-check.html"
  python3 - "$page" "$HERE/check.js" "$copy" <<'PY'
import sys
page, js, out = sys.argv[1:]
text = open(page, encoding="utf-8").read()
assert text.count("</body>") == 1
open(out, "w", encoding="utf-8").write(text.replace("</body>", "<script>\n" + open(js).read() + "</script>\n</body>"))
PY
  profile=$(mktemp -d)
  dom="$WORK/$(basename "$copy").dom"
  timeout 180 "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --user-data-dir="$profile" \
    --enable-logging=stderr --v=0 --virtual-time-budget=15000 --dump-dom "file://$copy" \
    > "$dom" 2> "$dom.log" || { rm -rf "$profile"; cat "$dom.log" >&2; fail "chromium failed on $page"; }
  rm -rf "$profile"
  if grep -F ":CONSOLE" "$dom.log"; then
    fail "$page: console messages when loading it (above)"
  fi
  local line
  line=$(grep -oE '<pre id="report-check">(ok|FAIL)[^<]*' "$dom" | sed 's/.*">//') ||
    fail "$page: check.js wrote nothing (see $dom)"
  echo "$page: $line"
  [ "$line" = "$expected" ] || fail "$page: expected '$expected'"
}
check "$WORK/bench/report.html" "ok images=4 plots=2 videos=0"
check "$WORK/run-report.html" "ok images=2 plots=2 videos=$videos"
echo "report pages load in Chromium without console messages; all images, plots and videos present"
