#!/usr/bin/env python3
"""Generate a labelled lip-sync training corpus with Flite and Festival voices (Debian packages).

usage: gen_festival_corpus.py OUT_DIR [--count N] [--seed S] [--first-id K] [--spontaneous]

Writes OUT_DIR/fNNNNN.wav (16 kHz mono 16-bit, as the synthesizers render it), OUT_DIR/fNNNNN.phones.tsv
(`start<TAB>end<TAB>PHONE`, ARPAbet without stress, `sil` for pauses; times are the synthesizer's own
segment end times: `flite -psdur`, or Festival's Segment relation) and OUT_DIR/train.manifest
(`id<TAB>phones.tsv<TAB>audio.wav<TAB>voice`, the format of gen_espeak_corpus.py, whose word list
and sentence maker are reused, so run this script from the same tools/ folder).

Voices (all US English or Scottish English, all under licenses that allow any use, including
commercial, with the copyright notice kept):
  flite:awb, flite:rms  CMU Flite 2.2 clustergen voices (Debian `flite` / `libflite1`) built from
                        the CMU ARCTIC databases of speakers awb and rms; Flite and CMU ARCTIC are
                        under CMU's free BSD-style license.
  flite:kal16           Flite's diphone voice of speaker kal (CMU, same license).
  festival:ked_diphone  Festival 2.5 with the CSTR/OGI diphone voice ked (Debian `festival`,
                        `festvox-kdlpc16k`, `festlex-cmu`); University of Edinburgh free license.
  festival:kal_diphone  Festival with kal (Debian `festvox-kallpc16k`), same license.
The CMU ARCTIC voice slt (flite:slt, festvox-us-slt-hts) is deliberately NOT used: the shared dev
file arctic_a0009 is slt's recording, so a voice trained on it would leak into the test. MBROLA
voices are not used either (their license forbids commercial use).

--spontaneous speaks what gen_espeak_corpus.py --spontaneous does (filled pauses, repeated words and
false starts spoken but left out of the script, a long pause inside most lines, up to 3 s of silence
at each end, levels 0 to -30 dB; the fillers as the words um, uh, er, hmm, which each synthesizer
pronounces its own way) and writes the clean scripts to OUT_DIR/transcripts.tsv.

Each utterance draws a voice, a speaking-rate stretch and a pitch (mean and range) from a seeded RNG,
so the corpus is deterministic for a given seed and package versions.
Requires: apt-get install flite festival festvox-kallpc16k festvox-kdlpc16k festlex-cmu
"""
import os
import random
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# Shared word list, sentence maker and label writers.
from gen_espeak_corpus import append_segment, sentence, spontaneous, write_labels, write_manifest  # noqa: E402

# Filled pauses as words, for synthesizers without phoneme input.
FILLER_WORDS = {"um": "um", "uh": "uh", "erm": "er", "hmm": "hmm"}

# Festival / Flite "radio" phone set (CMU, ARPAbet-like, lower case) -> ARPAbet of viseme_map.tsv.
# The schwa ax maps to AH as in CMUdict (AH0), which is how the real-speech alignments label it.
PHONES = {
    "pau": ["sil"], "h#": ["sil"], "brth": ["sil"],
    "aa": ["AA"], "ae": ["AE"], "ah": ["AH"], "ao": ["AO"], "aw": ["AW"], "ax": ["AH"],
    "axr": ["ER"], "ay": ["AY"], "eh": ["EH"], "er": ["ER"], "ey": ["EY"], "ih": ["IH"],
    "iy": ["IY"], "ow": ["OW"], "oy": ["OY"], "uh": ["UH"], "uw": ["UW"],
    "b": ["B"], "ch": ["CH"], "d": ["D"], "dh": ["DH"], "dx": ["D"], "f": ["F"], "g": ["G"],
    "hh": ["HH"], "jh": ["JH"], "k": ["K"], "l": ["L"], "el": ["AH", "L"], "m": ["M"],
    "em": ["AH", "M"], "n": ["N"], "en": ["AH", "N"], "nx": ["N"], "ng": ["NG"], "p": ["P"],
    "r": ["R"], "s": ["S"], "sh": ["SH"], "t": ["T"], "th": ["TH"], "v": ["V"], "w": ["W"],
    "y": ["Y"], "z": ["Z"], "zh": ["ZH"],
}

# (engine, voice, natural mean pitch in Hz for the pitch draw)
VOICES = [
    ("flite", "awb", 110.0),
    ("flite", "rms", 105.0),
    ("flite", "kal16", 105.0),
    ("festival", "ked_diphone", 105.0),
    ("festival", "kal_diphone", 105.0),
]


def synth_flite(voice, text, stretch, f0_mean, f0_std, wav_path):
    """Runs flite; returns [(phone, end_seconds)]."""
    out = subprocess.run(
        ["flite", "-voice", voice, "--setf", "duration_stretch=%.3f" % stretch,
         "--setf", "int_f0_target_mean=%.1f" % f0_mean, "--setf", "int_f0_target_stddev=%.1f" % f0_std,
         "-t", text, "-o", wav_path, "-psdur"],
        check=True, capture_output=True, text=True).stdout
    segs = []
    for token in out.split():
        name, _, end = token.rpartition(":")
        segs.append((name, float(end)))
    return segs


def scheme_string(text):
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def synth_festival(voice, text, stretch, f0_mean, f0_std, wav_path, scratch):
    """Runs festival in batch mode; returns [(phone, end_seconds)]."""
    script = os.path.join(scratch, "utt.scm")
    with open(script, "w") as f:
        f.write("(voice_%s)\n" % voice)
        f.write("(Parameter.set 'Duration_Stretch %.3f)\n" % stretch)
        f.write("(set! int_lr_params '((target_f0_mean %.1f) (target_f0_std %.1f) "
                "(model_f0_mean 170) (model_f0_std 34)))\n" % (f0_mean, f0_std))
        f.write("(set! utt (Utterance Text %s))\n(utt.synth utt)\n" % scheme_string(text))
        f.write("(utt.save.wave utt %s 'riff)\n" % scheme_string(wav_path))
        f.write("(mapcar (lambda (s) (format t \"SEG %s %f\\n\" (item.name s) (item.feat s \"end\"))) "
                "(utt.relation.items utt 'Segment))\n")
    out = subprocess.run(["festival", "-b", script], check=True, capture_output=True, text=True).stdout
    segs = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[0] == "SEG":
            segs.append((parts[1], float(parts[2])))
    return segs


def wav_seconds(path):
    import wave
    with wave.open(path) as w:
        return w.getnframes() / w.getframerate()


def join_parts(paths, gaps, lead, tail, gain, out_path):
    """Joins the mono 16-bit WAVs `paths` with `gaps[i]` seconds of silence before part i (and
    `lead` more before the first, `tail` after the last), scaled by `gain`; returns each part's
    start in seconds."""
    import array
    import wave
    samples, starts, rate = array.array("h"), [], None
    for path, gap in zip(paths, gaps):
        with wave.open(path) as w:
            rate = rate or w.getframerate()
            if w.getframerate() != rate or w.getnchannels() != 1 or w.getsampwidth() != 2:
                sys.exit("%s: expected mono 16-bit at %d Hz" % (path, rate))
            part = array.array("h", w.readframes(w.getnframes()))
        samples.extend([0] * int(((lead if not starts else 0.0) + gap) * rate))
        starts.append(len(samples) / rate)
        samples.extend(part)
    samples.extend([0] * int(tail * rate))
    scaled = array.array("h", (max(-32768, min(32767, int(round(x * gain)))) for x in samples))
    with wave.open(out_path, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(scaled.tobytes())
    return starts


def main():
    args = sys.argv[1:]
    if not args or args[0].startswith("-"):
        print(__doc__)
        sys.exit(2)
    out = args[0]
    count = int(args[args.index("--count") + 1]) if "--count" in args else 1000
    seed = int(args[args.index("--seed") + 1]) if "--seed" in args else 1
    first = int(args[args.index("--first-id") + 1]) if "--first-id" in args else 0
    spont = "--spontaneous" in args
    scripts = []
    os.makedirs(out, exist_ok=True)
    rng = random.Random(seed)
    unknown = {}
    manifest = []
    with tempfile.TemporaryDirectory() as scratch:
        for u in range(first, first + count):
            engine, voice, natural_f0 = rng.choice(VOICES)
            stretch = rng.uniform(0.8, 1.35)
            f0_mean = natural_f0 * rng.uniform(0.75, 1.6)
            f0_std = f0_mean * rng.uniform(0.05, 0.25)
            text = " ".join(sentence(rng) for _ in range(rng.randint(1, 3)))
            ident = "f%05d" % u
            wav_path = os.path.join(out, ident + ".wav")
            parts = spontaneous(rng, text, FILLER_WORDS) if spont else [text]
            part_paths = [os.path.join(scratch, "part%d.wav" % i) for i in range(len(parts))] if spont else [wav_path]
            try:
                part_segs = []
                for part, path in zip(parts, part_paths):
                    if engine == "flite":
                        part_segs.append(synth_flite(voice, part, stretch, f0_mean, f0_std, path))
                    else:
                        part_segs.append(synth_festival(voice, part, stretch, f0_mean, f0_std, path, scratch))
            except FileNotFoundError:
                sys.exit("%s not found: apt-get install flite festival festvox-kallpc16k "
                         "festvox-kdlpc16k festlex-cmu" % engine)
            if spont:
                gaps = [0.0] + [rng.uniform(0.6, 2.5) for _ in parts[1:]]
                lead, tail = rng.uniform(0.0, 3.0), rng.uniform(0.0, 3.0)
                gain = 10 ** (-rng.uniform(0.0, 30.0) / 20)
                # each part's segment ends, shifted to where the part starts (its own end clipped
                # to its length); the silence before it is a pause
                lengths = [wav_seconds(p) for p in part_paths]
                starts = join_parts(part_paths, gaps, lead, tail, gain, wav_path)
                segs = []
                for begin, length, ps in zip(starts, lengths, part_segs):
                    segs.append(("pau", begin))
                    segs.extend((name, begin + min(stop, length)) for name, stop in ps)
                scripts.append("%s\t%s" % (ident, text))
            else:
                segs = part_segs[0]
            end = wav_seconds(wav_path)
            rows = []
            start = 0.0
            for name, stop in segs:
                stop = min(stop, end)
                if stop <= start:
                    continue
                append_segment(rows, start, stop, name, PHONES, unknown)
                start = stop
            if rows and rows[-1][1] < end:
                rows.append((rows[-1][1], end, "sil"))
            manifest.append(write_labels(out, ident, rows, "%s:%s" % (engine, voice), text))
    write_manifest(out, manifest, "flite/festival corpus", seed)
    if spont:
        with open(os.path.join(out, "transcripts.tsv"), "w") as f:
            f.write("# id\tscript (what the line should say: fillers, repetitions and false starts left out)\n")
            f.write("\n".join(scripts) + "\n")
    if unknown:
        print("unmapped phones (labelled sil):", unknown, file=sys.stderr)
    print("wrote %d utterances to %s" % (count, out))


if __name__ == "__main__":
    main()
