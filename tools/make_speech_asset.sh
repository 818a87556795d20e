#!/bin/sh
# Synthesizes the bundled line of speech used by `examples/talk.rs` with espeak-ng (Debian
# package `espeak-ng`), so the project ships no third-party recording. Same espeak-ng version,
# same bytes.
set -e
cd "$(dirname "$0")/.."
espeak-ng -v en-us -s 150 -p 60 -w assets/audio/kiko_hello.wav \
  "Hello! I'm Kiko. Draw my eyes and my mouth with three quick strokes, and give me your voice."
echo "wrote assets/audio/kiko_hello.wav"
