#!/usr/bin/env python3
"""The plain energy gate that issue 19 compares closures against: the lips close (X) in the
frames whose level is below a threshold under the recording's loud frames, and open otherwise,
wider the louder the frame (B, C, D). No phones, no model.

usage: energy_gate.py MANIFEST OUT_DIR [--threshold-db -30 | --over-floor-db 10] [--fps 30]

Writes OUT_DIR/ID.tsv (Rhubarb's cue format, `time<TAB>shape`, the last line at the end of the
audio), what tools/score_set.py (../shared/tools) scores. The level of a frame is its RMS over
1/fps seconds in dB relative to the 95th percentile of the recording's frame levels, so the
threshold does not depend on the recording's gain; --over-floor-db instead closes the frames
less than that many dB above the recording's noise floor (its 5th percentile frame), which
follows the noise of a real recording.

Needs numpy and sox (Debian `sox`).
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from silver_align import read_audio, read_manifest  # noqa: E402

RATE = 16000


def levels(samples, fps):
    """dB of each frame against the 95th percentile frame (the loud speech), and the floor: the
    5th percentile frame (the recording's noise in pauses), at most 60 dB under the loud frames."""
    width = RATE // fps
    count = max(1, len(samples) // width)
    frames = np.pad(samples, (0, max(0, count * width - len(samples))))[: count * width].reshape(count, width)
    db = 10 * np.log10((frames ** 2).mean(1) + 1e-12)
    db -= np.percentile(db, 95)
    return db, max(np.percentile(db, 5), -60.0)


def cues(db, floor, threshold, over_floor, fps, duration):
    closed = db < threshold if over_floor is None else db < floor + over_floor
    shapes = np.where(closed, "X", np.where(db > -6, "D", np.where(db > -12, "C", "B")))
    rows, last = [], None
    for k, shape in enumerate(shapes):
        if shape != last:
            rows.append("%.3f\t%s" % (k / fps, shape))
            last = shape
    rows.append("%.3f\tX" % duration)
    return "\n".join(rows) + "\n"


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        print(__doc__)
        sys.exit(2)
    manifest, out = args[0], args[1]
    threshold = float(args[args.index("--threshold-db") + 1]) if "--threshold-db" in args else -30.0
    over_floor = float(args[args.index("--over-floor-db") + 1]) if "--over-floor-db" in args else None
    fps = int(args[args.index("--fps") + 1]) if "--fps" in args else 30
    os.makedirs(out, exist_ok=True)
    for ident, _, audio in read_manifest(manifest):
        samples = read_audio(audio, RATE)
        with open(os.path.join(out, ident + ".tsv"), "w") as f:
            db, floor = levels(samples, fps)
            f.write(cues(db, floor, threshold, over_floor, fps, len(samples) / RATE))


if __name__ == "__main__":
    main()
