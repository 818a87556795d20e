#!/usr/bin/env python3
"""Silver phone alignments for real speech that has a script but no alignment, by synthesis and
dynamic time warping: espeak-ng speaks the script in its language with exact phoneme times, and
the synthetic speech is warped onto the recording (MFCCs, DTW); the phone times follow the warp.

usage: silver_align.py OUT_DIR --dir DIR --language LANG [--voice VOICE] [--stop-onsets]
       silver_align.py OUT_DIR --manifest M --transcripts T [--voice en-us] [--stop-onsets]

--dir reads DIR/NAME.wav with its script DIR/NAME.txt (the layout of tools/fetch_real_speech.py);
--manifest reads an aligned set (`id<TAB>phones.tsv<TAB>audio`) and its transcripts
(`id<TAB>text` or `id<TAB>language<TAB>text`), to measure the method against the real alignment.
Writes OUT_DIR/ID.phones.tsv (ARPAbet mouth phones through assets/lipsync/ipa_phones.tsv, `sil`
for pauses), OUT_DIR/silver.manifest and OUT_DIR/transcripts.tsv (`id<TAB>language<TAB>text`), what
`lipsync_benchmark --manifest --transcripts` reads, and with --manifest OUT_DIR/agreement.tsv: per
file, the share of 30 fps frames on which the silver and the real alignment agree on the phone and
on "lips closed" (P B M and silence) and the median boundary offset of the closed stretches.

--stop-onsets starts each synthetic stop at its closure before the warp (`tools/stop_onsets.py`:
espeak-ng's events start a stop at its burst, leaving the closure's silence in the phone before),
so a closure is labelled as the stop, as a forced alignment of real speech labels it.

Why it is independent of the crate's analysis: the phones come from espeak-ng's own
pronunciation rules (not the crate's lexicons) and the times from a warp of plain MFCCs (not the
crate's acoustic model). It is a reference of lower precision than a hand or HMM alignment, so
tools/energy_gate.py and the crate are both scored against it and it is measured first on
English recordings that have a real alignment.

Needs numpy, sox (Debian `sox`) and libespeak-ng.so.1 (Debian `espeak-ng`).
"""
import ctypes
import os
import subprocess
import sys
import tempfile
import wave

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gen_espeak_corpus import (  # noqa: E402
    AUDIO_OUTPUT_SYNCHRONOUS, CALLBACK, ENDPAUSE, EVENT_PHONEME, POS_CHARACTER)
from gen_espeak_multilingual import INIT, phone_rows, read_inventory  # noqa: E402

RATE = 8000  # every signal is compared at telephone rate, the narrowest band of the recordings
HOP = 80  # 10 ms
WINDOW = 200  # 25 ms
FFT = 256
MELS = 24
CEPS = 13
FPS = 30
PAUSE_COST = float(os.environ.get('SILVER_PAUSE_COST', '10'))
CLOSED = {"P", "B", "M", "sil"}
# The level (c0) weighs twice and the deltas half: with every dimension equal, a long steady
# vowel (deltas near 0) matched the synthetic silence after the script better than its own
# vowel, so sentence-final syllables were labelled as pauses. Chosen against real alignments
# (README, "Real speech in other languages"); the environment variables reproduce the variants.
C0_WEIGHT = float(os.environ.get('SILVER_C0_WEIGHT', '2'))
DELTA_WEIGHT = float(os.environ.get('SILVER_DELTA_WEIGHT', '0.5'))


def read_audio(path, rate=RATE):
    """Mono float samples at `rate` (sox resamples and decodes any format it knows)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "a.wav")
        subprocess.run(["sox", "-R", "-V1", "-G", path, "-r", str(rate), "-c", "1", "-b", "16", out], check=True)
        with wave.open(out) as w:
            data = np.frombuffer(w.readframes(w.getnframes()), dtype="<i2").astype(np.float64)
    return data / 32768.0


def mel_bank():
    def mel(f):
        return 2595.0 * np.log10(1.0 + f / 700.0)

    edges = 700.0 * (10 ** (np.linspace(mel(100.0), mel(3800.0), MELS + 2) / 2595.0) - 1.0)
    bins = np.fft.rfftfreq(FFT, 1.0 / RATE)
    bank = np.zeros((MELS, len(bins)))
    for m in range(MELS):
        lo, mid, hi = edges[m], edges[m + 1], edges[m + 2]
        bank[m] = np.clip(np.minimum((bins - lo) / (mid - lo), (hi - bins) / (hi - mid)), 0.0, None)
    return bank


BANK = mel_bank()
DCT = np.cos(np.pi / MELS * (np.arange(MELS) + 0.5)[None, :] * np.arange(CEPS)[:, None])


def features(samples, rng):
    """MFCCs with deltas, normalised per utterance and weighted (C0_WEIGHT, DELTA_WEIGHT), one row
    per 10 ms."""
    x = samples + rng.normal(0.0, 1e-4, len(samples))  # a noise floor, so silence is not log(0)
    frames = max(1, 1 + (len(x) - WINDOW) // HOP)
    x = np.pad(x, (0, max(0, (frames - 1) * HOP + WINDOW - len(x))))
    idx = np.arange(WINDOW)[None, :] + HOP * np.arange(frames)[:, None]
    spec = np.abs(np.fft.rfft(x[idx] * np.hanning(WINDOW), FFT)) ** 2
    ceps = np.log(spec @ BANK.T + 1e-10) @ DCT.T
    delta = np.gradient(ceps, axis=0)
    f = np.hstack([ceps, delta])
    f = (f - f.mean(0)) / (f.std(0) + 1e-8)
    f[:, 0] *= C0_WEIGHT
    f[:, CEPS:] *= DELTA_WEIGHT
    return f


def dtw(a, b, pause_cost):
    """The cheapest monotone warp of the synthetic frames `a` onto the recording's frames `b`,
    where the recording may also pause between any two synthetic frames (a pause the script's
    punctuation does not mark): its frames are then matched to the recording's quietest frames'
    mean, at `pause_cost` to enter. Returns, for each frame of `b`, the frame of `a` it is paired
    with or -1 in such a pause, and the mean cost per step."""
    cost = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1))
    quiet = b[b[:, 0] <= np.percentile(b[:, 0], 10)].mean(0)
    pause = np.sqrt(((b - quiet) ** 2).sum(-1))
    pause_run = np.cumsum(pause)
    n, m = cost.shape
    warp = np.full((n, m), np.inf)  # on a synthetic frame
    held = np.full((n, m), np.inf)  # in a pause after a synthetic frame
    step = np.zeros((n, m), dtype=np.int8)  # 0 diagonal, 1 from above, 2 from the left, 3 out of a pause
    entered = np.zeros((n, m), dtype=bool)  # the pause began at this frame (else it went on)
    inf = np.array([np.inf])
    for i in range(n):
        if i == 0:
            enter = np.concatenate([[cost[0, 0]], np.full(m - 1, np.inf)])
            diag = above = out = np.full(m, np.inf)
        else:
            diag = np.concatenate([inf, warp[i - 1, :-1]])
            above = warp[i - 1]
            out = np.concatenate([inf, held[i - 1, :-1]])
            enter = cost[i] + np.minimum(np.minimum(diag, above), out)
        # the row's left-to-right recurrence in closed form: warp[i, j] = S[j] + min_k<=j (enter[k] - S[k])
        run = np.cumsum(cost[i])
        warp[i] = run + np.minimum.accumulate(enter - run)
        best = np.minimum(np.minimum(diag, above), out)
        step[i] = np.where(warp[i] < enter - 1e-9, 2, np.where(best == diag, 0, np.where(best == above, 1, 3)))
        # a pause entered from warp[i, k] and held to j: pause_run[j] - pause_run[k] + pause_cost + warp[i, k]
        start = np.concatenate([inf, np.minimum.accumulate(warp[i, :-1] + pause_cost - pause_run[:-1])])
        held[i] = pause_run + start
        entered[i] = np.concatenate([[False], warp[i, :-1] + pause_cost <= held[i, :-1] + 1e-9])
    pairs = np.zeros(m, dtype=np.int64)
    i, j, in_pause = n - 1, m - 1, held[n - 1, m - 1] < warp[n - 1, m - 1]
    while j >= 0:
        pairs[j] = -1 if in_pause else i
        if in_pause:
            in_pause = not entered[i, j]
            j -= 1
            continue
        if i == 0 and j == 0:
            break
        s = step[i, j]
        if s == 0:
            i, j = i - 1, j - 1
        elif s == 1:
            i -= 1
        elif s == 2:
            j -= 1
        else:
            i, j, in_pause = i - 1, j - 1, True
    return pairs, min(warp[-1, -1], held[-1, -1]) / (n + m)


class Speaker:
    """espeak-ng through its C API: samples and phoneme events for a text."""

    def __init__(self):
        self.lib = ctypes.CDLL("libespeak-ng.so.1")
        self.rate = self.lib.espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, None, INIT)
        if self.rate <= 0:
            sys.exit("espeak-ng failed to initialise (install the Debian package espeak-ng)")
        self.samples, self.events = [], []
        self.callback = CALLBACK(self.on_synth)
        self.lib.espeak_SetSynthCallback(self.callback)

    def on_synth(self, wav, n, events):
        if wav and n > 0:
            self.samples.extend(wav[:n])
        i = 0
        while events[i].type != 0:
            if events[i].type == EVENT_PHONEME:
                self.events.append((events[i].sample, events[i].id.decode("utf-8", "replace")))
            i += 1
        return 0

    def speak(self, voice, text):
        self.samples, self.events = [], []
        if self.lib.espeak_SetVoiceByName(voice.encode()) != 0:
            sys.exit("espeak-ng has no voice %r" % voice)
        data = text.encode()
        self.lib.espeak_Synth(data, len(data) + 1, 0, POS_CHARACTER, 0, ENDPAUSE, None, None)
        self.lib.espeak_Synchronize()
        return np.array(self.samples, dtype=np.float64) / 32768.0, self.rate, list(self.events)


# espeak-ng's English reduced vowel and syllabic mark, which the crate's lexicons never use
EXTRA = {"ᵻ": ["IH"], "\u0329": [], "\u032a": []}


def synthetic_rows(events, duration, rate, inventory, unknown):
    """espeak-ng's events as (start, end, ARPAbet phone) in the synthetic speech's seconds, from
    its own leading silence to a closing one."""
    rows = phone_rows([(0, "_")] + events, duration, rate, inventory, unknown)
    if rows and rows[-1][2] != "sil":
        rows.append((rows[-1][1], duration, "sil"))
    return rows


def resample(samples, rate):
    with tempfile.TemporaryDirectory() as tmp:
        src, dst = os.path.join(tmp, "s.wav"), os.path.join(tmp, "d.wav")
        with wave.open(src, "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(rate)
            w.writeframes((np.clip(samples, -1, 1) * 32767).astype("<i2").tobytes())
        return read_audio(src)


def silver(speaker, voice, text, audio_path, inventory, unknown, rng, stop_onsets=False):
    real = read_audio(audio_path)
    synth, rate, events = speaker.speak(voice, text)
    pad = np.zeros(int(0.1 * rate))  # a stretch of silence at each end for the recording's own
    synth = np.concatenate([pad, synth, pad])
    events = [(at + len(pad), name) for at, name in events]
    rows = synthetic_rows(events, len(synth) / rate, rate, inventory, unknown)
    if stop_onsets:
        import stop_onsets as onsets  # imports this module's readers, so not at the top

        rows, _ = onsets.move_onsets(rows, synth, rate, 10 ** (onsets.QUIET_DBFS / 20), onsets.STOPS)
        rows = [tuple(r) for r in rows]
    synth8 = resample(synth, rate)
    pairs, cost = dtw(features(synth8, rng), features(real, rng), PAUSE_COST)
    duration = len(real) / RATE
    phone_at = []  # the synthetic phone of each 10 ms frame
    k = 0
    for f in range(int(np.max(pairs)) + 1):
        t = (f + 0.5) / 100
        while k + 1 < len(rows) and rows[k][1] <= t:
            k += 1
        phone_at.append(rows[k][2])
    out = []
    for j, f in enumerate(pairs):
        phone = "sil" if f < 0 else phone_at[f]
        s, e = j * HOP / RATE, min(duration, (j + 1) * HOP / RATE)
        if out and out[-1][2] == phone:
            out[-1] = (out[-1][0], e, phone)
        else:
            out.append((s, e, phone))
    if out:
        out[-1] = (out[-1][0], duration, out[-1][2])
    return out, cost, duration


def read_manifest(path, rest=False):
    """A manifest's `(id, phones, audio)` rows, paths made absolute (relative ones are to its folder);
    with `rest`, `(id, phones, audio, further columns)`."""
    base = os.path.dirname(os.path.abspath(path))
    rows = []
    for line in open(path, encoding="utf-8"):
        if line.startswith("#") or not line.strip():
            continue
        fields = line.rstrip("\n").split("\t")
        row = (fields[0], os.path.join(base, fields[1]), os.path.join(base, fields[2]))
        rows.append(row + (fields[3:],) if rest else row)
    return rows


def read_phones(path):
    rows = []
    with open(path) as f:
        for line in f:
            p = line.rstrip("\n").split("\t")
            if len(p) >= 3:
                rows.append((float(p[0]), float(p[1]), p[2]))
    return rows


def frames(rows, duration):
    out = []
    for k in range(int(duration * FPS)):
        t = (k + 0.5) / FPS
        out.append(next((p for s, e, p in rows if s <= t < e), "sil"))
    return out


def closed_edges(rows):
    edges, inside = [], False
    for s, e, p in rows:
        if (p in CLOSED) != inside:
            edges.append(s)
            inside = p in CLOSED
    return edges


def agreement(gold, silver_rows, duration):
    g, s = frames(gold, duration), frames(silver_rows, duration)
    phone = sum(a == b for a, b in zip(g, s)) / max(1, len(g))
    closed = sum((a in CLOSED) == (b in CLOSED) for a, b in zip(g, s)) / max(1, len(g))
    ge, se = closed_edges(gold), closed_edges(silver_rows)
    offsets = [min(abs(x - y) for y in se) for x in ge] if se else []
    return phone, closed, float(np.median(offsets)) if offsets else float("nan")


def main():
    args = sys.argv[1:]
    if not args or args[0].startswith("-"):
        print(__doc__)
        sys.exit(2)
    out = args[0]

    def opt(name, default=None):
        return args[args.index(name) + 1] if name in args else default

    os.makedirs(out, exist_ok=True)
    language = opt("--language", "en")
    voice = opt("--voice", "en-us" if language == "en" else language)
    items = []  # (id, audio, language, text, gold phones or None)
    if "--dir" in args:
        folder = opt("--dir")
        for name in sorted(os.listdir(folder)):
            stem, ext = os.path.splitext(name)
            txt = os.path.join(folder, stem + ".txt")
            if ext in (".wav", ".flac") and os.path.exists(txt):
                text = open(txt, encoding="utf-8").read().strip()
                if text:
                    items.append((stem, os.path.abspath(os.path.join(folder, name)), language, text, None))
    else:
        scripts = {}
        for line in open(opt("--transcripts"), encoding="utf-8"):
            if line.startswith("#") or not line.strip():
                continue
            p = line.rstrip("\n").split("\t")
            scripts[p[0]] = (p[1], p[2]) if len(p) >= 3 else (language, p[1])
        for ident, phones, audio in read_manifest(opt("--manifest")):
            if ident in scripts:
                lang, text = scripts[ident]
                items.append((ident, audio, lang, text, read_phones(phones)))
    inventory = dict(read_inventory(), **EXTRA)
    speaker = Speaker()
    rng = np.random.default_rng(1)
    unknown, manifest_rows, script_rows, agree = {}, [], [], []
    for ident, audio, lang, text, gold in items:
        rows, cost, duration = silver(speaker, voice, text, audio, inventory, unknown, rng, "--stop-onsets" in args)
        with open(os.path.join(out, ident + ".phones.tsv"), "w") as f:
            f.write("".join("%.4f\t%.4f\t%s\n" % r for r in rows))
        manifest_rows.append("%s\t%s.phones.tsv\t%s" % (ident, ident, audio))
        script_rows.append("%s\t%s\t%s" % (ident, lang, text))
        if gold is not None:
            phone, closed, offset = agreement(gold, rows, duration)
            agree.append((ident, duration, phone, closed, offset, cost))
    with open(os.path.join(out, "silver.manifest"), "w") as f:
        f.write("# silver alignments by espeak-ng synthesis and DTW (tools/silver_align.py)\n")
        f.write("\n".join(manifest_rows) + "\n")
    with open(os.path.join(out, "transcripts.tsv"), "w", encoding="utf-8") as f:
        f.write("# id\tlanguage\ttext\n" + "\n".join(script_rows) + "\n")
    if agree:
        with open(os.path.join(out, "agreement.tsv"), "w") as f:
            f.write("# id\tseconds\tphone_agree\tclosed_agree\tclosed_edge_median_s\tdtw_cost\n")
            for row in agree:
                f.write("%s\t%.2f\t%.3f\t%.3f\t%.3f\t%.3f\n" % row)
                print("%-22s %6.2f s  phone %.3f  closed %.3f  edge %.3f s" % row[:5])
        seconds = sum(r[1] for r in agree)
        print("pooled: phone %.3f closed %.3f (time-weighted)" % (
            sum(r[1] * r[2] for r in agree) / seconds, sum(r[1] * r[3] for r in agree) / seconds))
    if unknown:
        print("IPA symbols outside the inventory (skipped):", unknown, file=sys.stderr)
    print("wrote %d silver alignments to %s" % (len(items), out))


if __name__ == "__main__":
    main()
