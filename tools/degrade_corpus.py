#!/usr/bin/env python3
"""Degrade a labelled speech corpus with sox, for choosing lip-sync constants on speech unlike the
clean training voices.

usage: degrade_corpus.py SRC_DIR OUT_DIR SEED [PREFIX]

Reads SRC_DIR/train.manifest (the output of gen_espeak_corpus.py or gen_festival_corpus.py, with
the .txt beside each file) and writes, for every utterance, OUT_DIR/PREFIX+ID.wav (16 kHz mono
16-bit) and OUT_DIR/PREFIX+ID.phones.tsv, through a chain drawn from a seeded RNG:
  tempo 0.8-1.5 (sox `tempo -s`, pitch kept; the label times are divided by the factor),
  reverb with probability 0.6 (reverberance 20-80 %, room scale 30-100 %),
  high-pass 80-300 Hz and low-pass 3400-7500 Hz,
  pink, white or brown noise mixed at 5-25 dB SNR (RMS), then normalised to -3 dBFS
(sox -R: its noise and dither repeat, so the output is the same for the same seed and sox).
Also writes OUT_DIR/transcripts.tsv (`id<TAB>text`, the benchmark's --transcripts), all.manifest,
tune.manifest (first half) and check.manifest (second half), and chains.txt (each file's chain).
Requires: sox (Debian package `sox`); standard library otherwise.
"""
import array
import math
import os
import random
import subprocess
import sys
import wave


def rms(path):
    with wave.open(path) as w:
        a = array.array("h", w.readframes(w.getnframes()))
    return math.sqrt(sum(x * x for x in a) / max(1, len(a))) or 1.0


def main():
    if len(sys.argv) < 4:
        print(__doc__)
        sys.exit(2)
    src, out, seed = sys.argv[1], sys.argv[2], int(sys.argv[3])
    prefix = sys.argv[4] if len(sys.argv) > 4 else ""
    rng = random.Random(seed)
    os.makedirs(out, exist_ok=True)
    rows = [l.rstrip("\n").split("\t") for l in open(os.path.join(src, "train.manifest")) if not l.startswith("#") and l.strip()]
    lines, texts, log = [], [], []
    for ident, phones, audio, voice in rows:
        oid = prefix + ident
        tempo = rng.uniform(0.8, 1.5)
        chain = ["tempo", "-s", "%.3f" % tempo]
        if rng.random() < 0.6:
            chain += ["reverb", "%d" % rng.randint(20, 80), "50", "%d" % rng.randint(30, 100)]
        chain += ["highpass", "%d" % rng.randint(80, 300), "lowpass", "%d" % rng.randint(3400, 7500)]
        chain += ["rate", "16000", "channels", "1"]
        clean = os.path.join(out, oid + ".clean.wav")
        subprocess.run(["sox", "-R", "-G", os.path.join(src, audio), "-b", "16", clean] + chain, check=True)
        with wave.open(clean) as w:
            duration = w.getnframes() / w.getframerate()
        snr = rng.uniform(5, 25)
        kind = rng.choice(["pinknoise", "whitenoise", "brownnoise"])
        noise = os.path.join(out, oid + ".noise.wav")
        subprocess.run(["sox", "-R", "-n", "-r", "16000", "-b", "16", "-c", "1", noise, "synth", "%.3f" % duration, kind, "vol", "0.3"], check=True)
        gain = rms(clean) / rms(noise) / (10 ** (snr / 20))
        subprocess.run(["sox", "-R", "-G", "-m", "-v", "1", clean, "-v", "%.5f" % gain, noise, os.path.join(out, oid + ".wav"), "norm", "-3"], check=True)
        os.remove(clean)
        os.remove(noise)
        with open(os.path.join(src, phones)) as f, open(os.path.join(out, oid + ".phones.tsv"), "w") as g:
            for l in f:
                a, b, p = l.rstrip("\n").split("\t")
                g.write("%.4f\t%.4f\t%s\n" % (float(a) / tempo, float(b) / tempo, p))
        text = open(os.path.join(src, ident + ".txt")).read().split("\t", 1)[1].strip()
        texts.append("%s\t%s" % (oid, text))
        lines.append("%s\t%s.phones.tsv\t%s.wav" % (oid, oid, oid))
        log.append("%s\t%s\t%s\tsnr=%.1f %s" % (oid, voice, " ".join(chain), snr, kind))
    half = len(lines) // 2
    for name, part in (("tune", lines[:half]), ("check", lines[half:]), ("all", lines)):
        with open(os.path.join(out, name + ".manifest"), "w") as f:
            f.write("\n".join(part) + "\n")
    with open(os.path.join(out, "transcripts.tsv"), "w") as f:
        f.write("\n".join(texts) + "\n")
    with open(os.path.join(out, "chains.txt"), "w") as f:
        f.write("\n".join(log) + "\n")
    print("wrote", len(lines), "utterances to", out)


if __name__ == "__main__":
    main()
