#!/usr/bin/env bash
# Headless screenshot of the report page, to check that it renders from disk
# with no network (tables readable, figures visible).
#
# usage: scripts/screenshot_report.sh [PAGE.html] [OUT.png] [WIDTHxHEIGHT]
#   PAGE defaults to results/report/index.html, OUT to report_screenshot.png,
#   size to 1400x2400. Installs Debian's `chromium` when it is missing.
set -euo pipefail

page="${1:-results/report/index.html}"
out="${2:-report_screenshot.png}"
size="${3:-1400x2400}"

if [ ! -f "$page" ]; then
    echo "no page at $page: run \`repro run report\` first" >&2
    exit 2
fi

if ! command -v chromium >/dev/null 2>&1; then
    echo "chromium not found: installing Debian's chromium (needs root)" >&2
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y chromium
fi

abs="$(cd "$(dirname "$page")" && pwd -P)/$(basename "$page")"
profile="$(mktemp -d)"
trap 'rm -rf "$profile"' EXIT

chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$profile" --screenshot="$out" --window-size="${size/x/,}" \
    "file://$abs"
echo "wrote $out" >&2
