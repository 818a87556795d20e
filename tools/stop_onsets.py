#!/usr/bin/env python3
"""Move each stop's start back to its closure's onset in a set labelled by espeak-ng's phoneme
events, and write the relabelled set (a measurement tool for issue 19; the audio is not copied).

usage: stop_onsets.py MANIFEST OUT_DIR [--quiet-dbfs -60] [--only P,B]

espeak-ng reports a stop (P B T D K G) as starting at its burst: the closure before it, which
espeak-ng synthesises as digital silence, lies inside the label of the phone before (a vowel, most
often). The lips are closed in that silence for P and B, so a lip-sync that closes them there is
scored as showing a vowel closed. This tool walks back from each stop's start in 5 ms steps while
the audio stays below --quiet-dbfs (RMS) and gives those steps to the stop, keeping at least 10 ms
of the phone before; stops after a pause are left alone. It prints how many stops moved and by how
much, and writes OUT_DIR/ID.phones.tsv and OUT_DIR/all.manifest (`id<TAB>phones<TAB>audio`, the
audio paths absolute, any further columns kept). Real recordings with a forced alignment (MFA, the dev set) already count
the closure in the stop; this is for the synthetic sets only. Needs numpy.
"""
import os
import sys
import wave

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from silver_align import read_manifest, read_phones  # noqa: E402

STOPS = {"P", "B", "T", "D", "K", "G"}
STEP = 0.005
KEEP = 0.010
QUIET_DBFS = -60.0


def read_wav(path):
    """Float samples of a 16-bit PCM WAV (the sets' own format), first channel."""
    with wave.open(path) as w:
        if w.getsampwidth() != 2:
            sys.exit(f"{path}: expected 16-bit PCM")
        data = np.frombuffer(w.readframes(w.getnframes()), dtype="<i2").astype(np.float64)
        data = data[:: w.getnchannels()]
        return data / 32768.0, w.getframerate()


def move_onsets(rows, samples, rate, quiet, stops):
    """The rows with each stop's start moved back over the quiet audio before it; and the moves."""
    rows = [list(r) for r in rows]
    moves = []
    for k in range(1, len(rows)):
        start, _, phone = rows[k]
        prev = rows[k - 1]
        if phone not in stops or prev[2] == "sil":
            continue
        t = start
        while t - STEP >= prev[0] + KEEP:
            seg = samples[int(round((t - STEP) * rate)):int(round(t * rate))]
            if len(seg) == 0 or np.sqrt(np.mean(seg ** 2)) > quiet:
                break
            t -= STEP
        if t < start:
            moves.append((phone, start - t))
            rows[k][0] = t
            prev[1] = t
    return rows, moves


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit(__doc__)
    manifest, out = args[0], args[1]
    quiet_db = float(args[args.index("--quiet-dbfs") + 1]) if "--quiet-dbfs" in args else QUIET_DBFS
    stops = set(args[args.index("--only") + 1].split(",")) if "--only" in args else STOPS
    quiet = 10 ** (quiet_db / 20)
    os.makedirs(out, exist_ok=True)
    lines = [f"# {manifest} with stop onsets at the closure (tools/stop_onsets.py, {quiet_db:g} dBFS)\n"]
    total = 0
    moved = []
    for ident, phones, audio, further in read_manifest(manifest, rest=True):
        samples, rate = read_wav(audio)
        labelled = read_phones(phones)
        rows, moves = move_onsets(labelled, samples, rate, quiet, stops)
        total += sum(1 for r in labelled if r[2] in stops)
        moved += moves
        with open(os.path.join(out, f"{ident}.phones.tsv"), "w") as f:
            f.writelines(f"{s:.4f}\t{e:.4f}\t{p}\n" for s, e, p in rows)
        # the further columns (a voice for train_lipsync's --hold-out) are kept
        lines.append("\t".join([ident, f"{ident}.phones.tsv", os.path.abspath(audio)] + further) + "\n")
    with open(os.path.join(out, "all.manifest"), "w") as f:
        f.writelines(lines)
    for group in (("P", "B"), ("T", "D", "K", "G")):
        ms = [d for p, d in moved if p in group]
        if ms:
            print(f"{'/'.join(group)}: {len(ms)} moved, mean {1000 * np.mean(ms):.0f} ms, median {1000 * np.median(ms):.0f} ms")
    print(f"{len(moved)} of {total} stops moved back to their closure")


if __name__ == "__main__":
    main()
