#!/usr/bin/env python3
"""Speech with exact phone times from Festival's voices in languages other than English, to measure
on: a synthesizer the lip-sync models never heard, a language they never heard (Catalan), and a
check of tools/silver_align.py outside English.

usage: gen_festival_languages.py OUT_DIR [--language it|ca] [--seed S] [--repeats N]

`it`: the Italian sentences of tools/data/multilingual_sentences.tsv, spoken by each of Festival's
two Italian diphone voices (`pc_diphone`, male, Debian `festvox-itapc16k`; `lp_diphone`, female,
`festvox-italp16k`; the Italian FESTIVAL Modules of ISTC-SPFD CNR and ITC-irst, GPL-2+) N times
(default 2). `ca`: the Catalan sentences of tools/data/festival_sentences.tsv (the project's own),
spoken by the HTS voice `upc_ca_ona_hts` (Universitat Politecnica de Catalunya, LGPL-2.1+; Debian
`festvox-ca-ona-hts`) N times (default 4). Each line at a random duration stretch of 0.85-1.25;
needs `festival`. Writes OUT_DIR/xNNN.wav (16 kHz, x the language's first letter),
OUT_DIR/xNNN.phones.tsv (`start<TAB>end<TAB>PHONE`: Festival's Segment relation, its phones mapped
to the ARPAbet phone of the nearest mouth, `sil` for pauses), OUT_DIR/all.manifest and
OUT_DIR/transcripts.tsv (`id<TAB>language<TAB>text`), what `lipsync_benchmark --manifest
--transcripts` and silver_align.py --manifest read. The audio is for measuring here and is never
redistributed.
"""
import os
import random
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
# Festival's phone sets (italian_scm/italian_phoneset.scm, upc_catalan/upc_catalan_phones-central.scm;
# a trailing 1 marks stress) to the ARPAbet phone of the nearest mouth; geminates are two segments
COMMON = {
    "i": "IY", "e": "EY", "E": "EH", "a": "AA", "o": "OW", "O": "AO", "u": "UW", "j": "Y", "w": "W",
    "p": "P", "t": "T", "k": "K", "b": "B", "d": "D", "g": "G", "f": "F", "s": "S", "S": "SH",
    "v": "V", "z": "Z", "Z": "ZH", "m": "M", "n": "N", "J": "N", "ng": "NG", "l": "L", "L": "L",
    "r": "R", "tS": "CH", "dZ": "JH", "ts": "T", "dz": "D", "#": "sil", "pau": "sil", "_": "sil",
}
LANGUAGES = {
    "it": {"voices": ("voice_pc_diphone", "voice_lp_diphone"), "repeats": 2,
           "sentences": "multilingual_sentences.tsv", "phones": COMMON},
    "ca": {"voices": ("voice_upc_ca_ona_hts",), "repeats": 4, "sentences": "festival_sentences.tsv",
           "phones": dict(COMMON, ax="AH", rr="R")},
}


def main():
    args = sys.argv[1:]
    if not args or args[0].startswith("-"):
        print(__doc__)
        sys.exit(2)
    out = args[0]
    language = args[args.index("--language") + 1] if "--language" in args else "it"
    if language not in LANGUAGES:
        sys.exit("--language %s: expected one of %s" % (language, ", ".join(LANGUAGES)))
    spec = LANGUAGES[language]
    seed = int(args[args.index("--seed") + 1]) if "--seed" in args else 11
    repeats = int(args[args.index("--repeats") + 1]) if "--repeats" in args else spec["repeats"]
    os.makedirs(out, exist_ok=True)
    sentences = [line.rstrip("\n").split("\t")[1]
                 for line in open(os.path.join(HERE, "data", spec["sentences"]), encoding="utf-8")
                 if line.startswith(language + "\t")]
    rng = random.Random(seed)
    manifest, scripts, unknown = [], [], set()
    script_path = os.path.join(out, "utterance.scm")
    k = 0
    for _ in range(repeats):
        for voice in spec["voices"]:
            for text in sentences:
                ident = "%s%03d" % (language[0], k)
                k += 1
                wav = os.path.join(out, ident + ".wav")
                scheme = (
                    "(%s)\n(Parameter.set 'Duration_Stretch %.3f)\n"
                    "(set! u (utt.synth (Utterance Text \"%s\")))\n(utt.save.wave u \"%s\" 'riff)\n"
                    "(mapcar (lambda (x) (format t \"SEG %%s %%f\\n\" (item.name x) (item.feat x \"end\")))"
                    " (utt.relation.items u 'Segment))\n" % (voice, rng.uniform(0.85, 1.25), text.replace('"', ""), wav))
                with open(script_path, "wb") as f:
                    f.write(scheme.encode("latin-1", "replace"))  # both languages' front ends read Latin-1
                done = subprocess.run(["festival", "--batch", script_path], capture_output=True, check=True)
                rows, start = [], 0.0
                for line in done.stdout.decode("latin-1").splitlines():
                    if not line.startswith("SEG "):
                        continue
                    name, end = line.split()[1:3]
                    phone = spec["phones"].get(name.rstrip("1"))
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
                scripts.append("%s\t%s\t%s" % (ident, language, text))
    os.remove(script_path)
    with open(os.path.join(out, "all.manifest"), "w") as f:
        f.write("# Festival, %s (tools/gen_festival_languages.py), seed %d\n" % (language, seed))
        f.write("\n".join(manifest) + "\n")
    with open(os.path.join(out, "transcripts.tsv"), "w", encoding="utf-8") as f:
        f.write("# id\tlanguage\ttext\n" + "\n".join(scripts) + "\n")
    if unknown:
        print("Festival phones outside the map (labelled AH):", sorted(unknown), file=sys.stderr)
    print("wrote %d utterances to %s" % (k, out))


if __name__ == "__main__":
    main()
