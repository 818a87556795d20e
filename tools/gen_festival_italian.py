#!/usr/bin/env python3
"""Italian speech with exact phone times from Festival's two Italian diphone voices, to measure on:
a synthesizer the lip-sync models never heard, and a check of tools/silver_align.py in a language
other than English.

usage: gen_festival_italian.py OUT_DIR [--seed S] [--repeats N]

Speaks the Italian sentences of tools/data/multilingual_sentences.tsv with each voice (`pc_diphone`,
male, Debian `festvox-itapc16k`; `lp_diphone`, female, `festvox-italp16k`; the Italian FESTIVAL
Modules of ISTC-SPFD CNR and ITC-irst, GPL-2+; needs `festival` too) N times (default 2), each at a
random duration stretch of 0.85-1.25. Writes OUT_DIR/iNNN.wav (16 kHz), OUT_DIR/iNNN.phones.tsv
(`start<TAB>end<TAB>PHONE`: Festival's Segment relation, its Italian phones mapped to the ARPAbet
phone of the nearest mouth, `sil` for pauses), OUT_DIR/all.manifest and OUT_DIR/transcripts.tsv
(`id<TAB>it<TAB>text`), what `lipsync_benchmark --manifest --transcripts` and silver_align.py
--manifest read. The audio is for measuring here and is never redistributed.
"""
import os
import random
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
VOICES = ("voice_pc_diphone", "voice_lp_diphone")
# Festival's Italian phone set (italian_scm/italian_phoneset.scm; a trailing 1 marks stress) to the
# ARPAbet phone of the nearest mouth; geminates are two segments
PHONES = {
    "i": "IY", "e": "EY", "E": "EH", "a": "AA", "o": "OW", "O": "AO", "u": "UW", "j": "Y", "w": "W",
    "p": "P", "t": "T", "k": "K", "b": "B", "d": "D", "g": "G", "f": "F", "s": "S", "S": "SH",
    "v": "V", "z": "Z", "Z": "ZH", "m": "M", "n": "N", "J": "N", "ng": "NG", "l": "L", "L": "L",
    "r": "R", "tS": "CH", "dZ": "JH", "ts": "T", "dz": "D", "#": "sil", "pau": "sil",
}


def main():
    args = sys.argv[1:]
    if not args or args[0].startswith("-"):
        print(__doc__)
        sys.exit(2)
    out = args[0]
    seed = int(args[args.index("--seed") + 1]) if "--seed" in args else 11
    repeats = int(args[args.index("--repeats") + 1]) if "--repeats" in args else 2
    os.makedirs(out, exist_ok=True)
    sentences = [line.rstrip("\n").split("\t")[1]
                 for line in open(os.path.join(HERE, "data", "multilingual_sentences.tsv"), encoding="utf-8")
                 if line.startswith("it\t")]
    rng = random.Random(seed)
    manifest, scripts, unknown = [], [], set()
    script_path = os.path.join(out, "utterance.scm")
    k = 0
    for _ in range(repeats):
        for voice in VOICES:
            for text in sentences:
                ident = "i%03d" % k
                k += 1
                wav = os.path.join(out, ident + ".wav")
                scheme = (
                    "(%s)\n(Parameter.set 'Duration_Stretch %.3f)\n"
                    "(set! u (utt.synth (Utterance Text \"%s\")))\n(utt.save.wave u \"%s\" 'riff)\n"
                    "(mapcar (lambda (x) (format t \"SEG %%s %%f\\n\" (item.name x) (item.feat x \"end\")))"
                    " (utt.relation.items u 'Segment))\n" % (voice, rng.uniform(0.85, 1.25), text.replace('"', ""), wav))
                with open(script_path, "wb") as f:
                    f.write(scheme.encode("latin-1", "replace"))  # Festival's Italian reads Latin-1
                done = subprocess.run(["festival", "--batch", script_path], capture_output=True, check=True)
                rows, start = [], 0.0
                for line in done.stdout.decode("latin-1").splitlines():
                    if not line.startswith("SEG "):
                        continue
                    name, end = line.split()[1:3]
                    phone = PHONES.get(name.rstrip("1"))
                    if phone is None:
                        unknown.add(name)
                        phone = "AH"
                    end = float(end)
                    if rows and rows[-1][2] == phone == "sil":
                        rows[-1] = (rows[-1][0], end, phone)
                    else:
                        rows.append((start, end, phone))
                    start = end
                with open(os.path.join(out, ident + ".phones.tsv"), "w") as f:
                    f.write("".join("%.4f\t%.4f\t%s\n" % r for r in rows))
                manifest.append("%s\t%s.phones.tsv\t%s.wav" % (ident, ident, ident))
                scripts.append("%s\tit\t%s" % (ident, text))
    os.remove(script_path)
    with open(os.path.join(out, "all.manifest"), "w") as f:
        f.write("# Festival Italian diphone voices (tools/gen_festival_italian.py), seed %d\n" % seed)
        f.write("\n".join(manifest) + "\n")
    with open(os.path.join(out, "transcripts.tsv"), "w", encoding="utf-8") as f:
        f.write("# id\tlanguage\ttext\n" + "\n".join(scripts) + "\n")
    if unknown:
        print("Festival phones outside the map (labelled AH):", sorted(unknown), file=sys.stderr)
    print("wrote %d utterances to %s" % (k, out))


if __name__ == "__main__":
    main()
