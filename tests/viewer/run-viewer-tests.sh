#!/usr/bin/env bash
# Runs the web viewer's own tests (viewer/tests: the format parsers and the page in headless
# chromium): `npm ci` when viewer/node_modules is missing or older than package-lock.json, then
# `npm run build` and `npm test`. Exits 77 (CTest SKIP_RETURN_CODE) when chromium is absent.
#   run-viewer-tests.sh VIEWER_DIR SCREENSHOT_DIR
set -euo pipefail
viewer_dir=$1
shot_dir=$2
chromium=${CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$chromium" ]; then
  echo "SKIP: $chromium is missing (apt-get install -y chromium, or scripts/setup.sh); the viewer's browser tests need it"
  exit 77
fi
command -v npm >/dev/null || { echo "npm is missing: run scripts/setup.sh"; exit 1; }
cd "$viewer_dir"
if [ ! -f node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  echo "viewer: npm ci"
  npm ci --no-audit --no-fund --loglevel=error
fi
npm run build --silent
VIEWER_SCREENSHOT_DIR="$shot_dir" CHROMIUM="$chromium" npm test --silent
