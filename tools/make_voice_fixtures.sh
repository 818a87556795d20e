#!/usr/bin/env bash
# Makes the small voice-line fixtures of tests/fixtures/voice/: one espeak-ng sentence as WAV
# (22.05 kHz mono 16-bit, the reference) and the same samples as FLAC, Ogg Vorbis and MP3, which
# the audio tests decode and compare with the WAV. Deterministic for one set of tool versions;
# the tests compare each file with the WAV committed beside it, so a rebuild with other versions
# keeps them passing.
#
# Needs the Debian packages espeak-ng, flac, vorbis-tools (oggenc) and lame:
#   sudo apt-get install -y espeak-ng flac vorbis-tools lame
#   bash tools/make_voice_fixtures.sh [OUT_DIR]   # default tests/fixtures/voice
set -euo pipefail

out="${1:-tests/fixtures/voice}"
mkdir -p "$out"
for tool in espeak-ng flac oggenc lame; do
    command -v "$tool" >/dev/null || { echo "missing $tool: apt-get install -y espeak-ng flac vorbis-tools lame" >&2; exit 2; }
done

# espeak-ng writes 22.05 kHz mono 16-bit PCM.
espeak-ng -v en-us -s 160 -w "$out/line.wav" "Maybe we should meet for food."
# Lossless: the decoded samples must equal the WAV's exactly.
flac --silent --force --best --no-seektable -o "$out/line.flac" "$out/line.wav"
# Lossy at a game-typical quality; --serial fixes Ogg's random stream serial for reproducibility.
oggenc --quiet --quality 4 --serial 14 -o "$out/line.ogg" "$out/line.wav"
# CBR 64 kbit/s; LAME's Info tag records the encoder delay and padding, so a gapless decoder
# returns exactly the WAV's length.
lame --quiet --cbr -b 64 --noreplaygain "$out/line.wav" "$out/line.mp3"
ls -l "$out"
