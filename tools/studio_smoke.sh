#!/usr/bin/env bash
# Smoke run of the studio: starts the real app under Xvfb (Mesa's CPU Vulkan driver renders),
# runs the in-app `smoke` script (open the demo, a stroke on each slot with the playhead at 1 s,
# play one second, save, screenshot) and checks that the app exited cleanly and that the saved
# cutscene and the screenshot exist. The script waits by frames, not seconds, so a slow renderer
# only makes it slower. The binary runs as a copy moved to a folder of its own, with no source
# tree or assets/ beside it and no cargo variables, as a shipped tool would: the demo, Kiko and
# the voice line must come from the bundled files compiled into it.
#
#   tools/studio_smoke.sh [screenshot.png]     (default: a temporary file; docs/studio.png to update the README's)
#
# Uses the shared target dir when CARGO_TARGET_DIR is set; needs xvfb-run.
set -euo pipefail
cd "$(dirname "$0")/.."

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
screenshot="$(realpath -m "${1:-$work/studio.png}")"
saved="$work/smoke.cutscene.ron"
# per-user data (settings, profiles, autosave) of the run stay in the temporary folder
export SKETCH_FACE_STUDIO_DIR="$work/data"

command -v xvfb-run >/dev/null || { echo "studio_smoke: xvfb-run is not installed (apt-get install -y xvfb)" >&2; exit 1; }

# the features to build with (CI passes --all-features to reuse the test build)
features="${STUDIO_SMOKE_FEATURES:---features studio}"
cargo build $features --example studio
built="${CARGO_TARGET_DIR:-target}/debug/examples/studio"
[ -x "$built" ] || { echo "studio_smoke: the built studio $built is missing" >&2; exit 1; }
mkdir -p "$work/moved"
cp "$built" "$work/moved/studio"
start=$(date +%s)
# a generous limit: the first frames on lavapipe take seconds
if ! (cd "$work/moved" && env -u CARGO_MANIFEST_DIR -u BEVY_ASSET_ROOT timeout 900 xvfb-run -a -s "-screen 0 1280x720x24" \
    ./studio --mute --script smoke --screenshot "$screenshot" --save "$saved") \
    >"$work/log" 2>&1; then
  echo "studio_smoke: the app failed; its log:" >&2
  grep -v -e '^ALSA lib' -e 'XDG_RUNTIME_DIR' "$work/log" | tail -40 >&2
  exit 1
fi
seconds=$(( $(date +%s) - start ))

[ -s "$saved" ] || { echo "studio_smoke: the saved cutscene $saved is missing" >&2; exit 1; }
grep -q "time: 1.0" "$saved" || { echo "studio_smoke: the saved cutscene has no key at 1.0 s" >&2; exit 1; }
# the demo came from the binary: its script and the bundled character, written to the data folder
grep -q "Draw my eyes and my mouth" "$saved" || { echo "studio_smoke: the saved cutscene is not the bundled demo" >&2; exit 1; }
grep -q "look: Camera" "$saved" || { echo "studio_smoke: the saved cutscene lost the demo's gaze lane" >&2; exit 1; }
grep -q "bundled/characters/kiko.glb" "$saved" || { echo "studio_smoke: the saved cutscene does not name the bundled Kiko" >&2; exit 1; }
[ -s "$screenshot" ] || { echo "studio_smoke: the screenshot $screenshot is missing" >&2; exit 1; }
head -c 8 "$screenshot" | od -An -tx1 | grep -q "89 50 4e 47" || { echo "studio_smoke: $screenshot is not a PNG" >&2; exit 1; }
grep -E "studio script: (ready|played|done)" "$work/log" | sed -e 's/.*studio script: /  /'
echo "studio_smoke: ok in ${seconds} s (saved cutscene and screenshot $screenshot)"
