#!/bin/sh
# Opens a sample experiment report in headless Chromium (from disk, no server, network off) and
# checks that it loads, that every plot is drawn with one line per configuration, and that the
# page logs nothing to the console. Usage: browser_check.sh SAMPLE_PROGRAM OUT_DIR
set -eu
sample=$1
out=$2
chrome=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$chrome" ]; then
  echo "chromium is not installed (apt-get install -y chromium): skipped"
  exit 77
fi
rm -rf "$out"
"$sample" "$out"
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
flags="--headless --no-sandbox --disable-gpu --disable-background-networking --no-first-run --user-data-dir=$profile"
# Requests to anything but file:// fail, so a page that needs the network shows up as a console error.
timeout 90 "$chrome" $flags --enable-logging=stderr --v=0 --host-resolver-rules="MAP * ~NOTFOUND" \
  --dump-dom "file://$out/report.html" >"$out/dom.html" 2>"$out/chromium.log" || {
  echo "chromium failed"; cat "$out/chromium.log"; exit 1; }
timeout 90 "$chrome" $flags --hide-scrollbars --window-size=1400,2400 --screenshot="$out/report.png" \
  "file://$out/report.html" >/dev/null 2>&1 || { echo "screenshot failed"; exit 1; }

fail=0
grep -q '<h1>sample-tree-size</h1>' "$out/dom.html" || { echo "page did not load (no title in the DOM)"; fail=1; }
plots=$(grep -o '<svg class="plot"' "$out/dom.html" | wc -l)
files=$(ls "$out/plots" | grep -c '\.svg$')
echo "plots in the DOM: $plots, plot files: $files"
[ "$plots" -eq 6 ] || { echo "expected 6 plots (five per scan, coverage against robot time)"; fail=1; }
[ "$plots" -eq "$files" ] || { echo "plots in the page and in plots/ differ"; fail=1; }
# Lines per plot: one per configuration (5), each with points.
counts=$(awk 'BEGIN { RS = "<svg class=\"plot\"" } NR > 1 { n = gsub(/class="line" data-series="[^"]*" d="M[^"]*L/, "&"); print n }' "$out/dom.html" | tr '\n' ' ')
echo "lines per plot: $counts"
for n in $counts; do [ "$n" -eq 5 ] || { echo "a plot does not have 5 drawn lines"; fail=1; }; done
bands=$(grep -o 'class="band"' "$out/dom.html" | wc -l)
echo "CI bands: $bands"
[ "$bands" -ge 5 ] || { echo "expected CI bands"; fail=1; }
if grep -q 'CONSOLE' "$out/chromium.log"; then
  echo "console messages:"; grep 'CONSOLE' "$out/chromium.log"; fail=1
fi
[ -s "$out/report.png" ] || { echo "no screenshot"; fail=1; }
exit $fail
