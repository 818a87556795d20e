#!/usr/bin/env python3
"""Generate a labelled lip-sync training corpus with espeak-ng (Debian package `espeak-ng`).

usage: gen_espeak_corpus.py OUT_DIR [--count N] [--seed S] [--fillers | --spontaneous]

Writes OUT_DIR/uNNNNN.wav (22.05 kHz mono 16-bit, as espeak-ng renders it), OUT_DIR/uNNNNN.phones.tsv
(`start<TAB>end<TAB>PHONE`, ARPAbet without stress, `sil` for pauses; times from espeak-ng's phoneme
events, the same API that made the shared espeak test files) and OUT_DIR/train.manifest
(`id<TAB>phones.tsv<TAB>audio.wav<TAB>voice`, the format of the shared speech manifests plus the
espeak-ng voice, which training uses to hold out whole voices for validation).

Sentences are random sequences of common English words drawn from the list below with a seeded RNG,
spoken by many en-us voice variants at random rates, pitches and pitch ranges, so the corpus is
deterministic for a given seed and espeak-ng version. Only the standard library and
libespeak-ng.so.1 (through ctypes) are needed. The audio is espeak-ng output, free to use.

--fillers inserts one or two filled pauses (um, hmm, erm, uh, with a comma) into each utterance's
script: even ids speak them as espeak-ng says them (a short nasal), odd ids hummed (a long final
nasal, phoneme input), so an aligner's handling of filled pauses can be measured both ways. The
script with the fillers goes to the .txt; the labels are what was spoken.

--spontaneous speaks what a real voice line has and its script omits: filled pauses (um, uh, er,
hmm), repeated words and false starts ("we we", "the- the"), a long pause (0.6-2.5 s) inside the
line, leading and trailing silence of up to 3 s, at a random level (0 to -30 dB). The .txt and
OUT_DIR/transcripts.tsv (`id<TAB>text`, what `lipsync_benchmark --transcripts` reads) hold the
clean script, without any of these; the labels are what was spoken.
"""
import ctypes
import os
import random
import sys
import wave

WORDS = """
the a an and but or so if of to in on at by for with from up down out over under about into
through after before between against during without again then once here there when where why how
all any both each few more most other some such no nor not only own same than too very can will
just should now i me my we our you your he him his she her it its they them their what which who
this that these those am is are was were be been being have has had do does did say said make made
go went gone take took see saw come came know knew get got give gave find found think thought tell
told become left feel felt put bring begin keep hold stand hear heard let mean set meet run pay sit
speak lie lead read grow lose fall send build understand draw break spend cut rise drive buy wear
choose seek throw catch deal win forgive sell fight hide ride shake bite sleep swim sing ring drink
shut teach fly beat blow bear dig feed hang hit hurt kick kiss laugh live look love move open close
play pull push reach rest rub seem shout show smile stop talk touch try turn use wait walk want
wash watch wish work worry zip zoom jump judge join joke juice jar jeep jelly jewel
time year people way day man thing woman life child world school state family student group
country problem hand part place case week company system program question government number night
point home water room mother area money story fact month lot right study book eye job word business
issue side kind head house service friend father power hour game line end member law car city
community name president team minute idea kid body information back parent face others level office
door health person art war history party result change morning reason research girl guy moment air
teacher force education foot boy age policy music market sense nation plan college interest death
experience effect class control care field development role effort rate heart drug show leader
light voice wife police mind price report decision son view relationship town road arm difference
value building action model season society tax director position player record paper space ground
form event official matter center couple site project activity star table need court oil situation
cost industry figure street image phone data picture practice piece land product doctor wall patient
worker news test movie north love support technology step baby computer type attention film tree
source organization hair window evidence population truth song bed bottle mouth lip lamb palm
bubble pepper maybe mumble pebble ample simple problem combine member number maybe probably
beautiful mobile happy puppy apple paper hamburger jumping bamboo pumpkin summer hammer
good new first last long great little old big high different small large next early young
important public bad able black white red blue green yellow purple brown orange pink gray
free full sure real best better true whole clear recent certain strong possible special hard
easy cold hot warm cool dark deep soft quiet loud quick slow fast smooth rough sweet sour bitter
fresh clean dirty empty heavy thin thick wide narrow sharp round square flat bright shiny wet dry
one two three four five six seven eight nine ten eleven twelve twenty thirty hundred thousand
million always never often sometimes usually really almost already also away even ever maybe
perhaps quite rather soon still today tomorrow yesterday together tonight well yes yeah okay
please thanks hello goodbye sorry oh wow hmm ahh ooh ouch
measure pleasure treasure vision usual beige garage genre azure casual
thank think thin thumb both bath with that they the there this though breathe mouth
ship shop shoe sugar chair cheese church chip choose watch catch much such
fish five fire off leaf laugh phone photo coffee voice very vote wave live give seven
zoo zero busy lazy rose nose music cousin
father calm palm spa odd hot not lot cot top
cat bat hat fat map cap bad sad dad glad lamp camp
bed red head said bread dress pen ten men
bit sit fit hit kit lip ship tip win spin
beat seat feet meet heat sheep key tea see free
boot shoe two true blue food moon soon room juice
put foot book look cook good wood could should would full pull
but cut shut love above money sun run fun done
bird word heard learn turn burn her fur sir nurse
bought caught thought saw law draw walk talk dog
boat coat go no so show slow road home phone
bait gate late plate day say way may rain train
bite kite light night my by buy tie high sky
out about shout house mouse now how cow town down
boy toy joy coin noise voice oil
yellow yes you young year yard
wool wait walk want water weather whale wheel
ring sing song long strong thing king bring morning evening
little bottle battle middle table people purple apple
""".split()

# espeak-ng en-us phoneme mnemonics -> ARPAbet (a list: diphthong-plus-schwa or syllabic ones are split)
PHONES = {
    "_": ["sil"], "_:": ["sil"], "_!": ["sil"], "_^_": ["sil"], "||": ["sil"], "_;_": ["sil"], "?": ["sil"],
    "p": ["P"], "b": ["B"], "t": ["T"], "d": ["D"], "k": ["K"], "g": ["G"], "t#": ["T"], "d#": ["D"],
    "t2": ["T"], "d2": ["D"], "k2": ["K"], "*": ["D"], "t[": ["T"], "x": ["K"],
    "f": ["F"], "v": ["V"], "T": ["TH"], "D": ["DH"], "s": ["S"], "z": ["Z"], "S": ["SH"], "Z": ["ZH"],
    "tS": ["CH"], "dZ": ["JH"], "h": ["HH"], "m": ["M"], "n": ["N"], "N": ["NG"], "l": ["L"],
    "r": ["R"], "r-": ["R"], "j": ["Y"], "w": ["W"], "n-": ["AH", "N"], "m-": ["AH", "M"],
    "l/": ["L"], "l/2": ["L"], "l-": ["AH", "L"], "@L": ["AH", "L"], "W": ["W"], "z/2": ["Z"],
    "@": ["AH"], "@2": ["AH"], "@5": ["AH"], "@-": ["AH"], "a#": ["AH"], "3": ["ER"], "3:": ["ER"],
    "3:r": ["ER"], "a": ["AE"], "aa": ["AE"], "A:": ["AA"], "A@": ["AA", "R"], "A": ["AA"], "0": ["AA"],
    "0:": ["AO"], "O:": ["AO"], "O": ["AO"], "O@": ["AO", "R"], "o@": ["AO", "R"], "O2": ["AO"],
    "V": ["AH"], "E": ["EH"], "E2": ["EH"], "e@": ["EH", "R"], "eI": ["EY"], "I": ["IH"], "I#": ["IH"],
    "I2": ["IH"], "i": ["IY"], "i:": ["IY"], "i@": ["IY", "ER"], "i@3": ["IY", "ER"], "U": ["UH"],
    "u:": ["UW"], "U@": ["UH", "R"], "u@": ["UW", "ER"], "aI": ["AY"], "aI@": ["AY", "ER"],
    "aI3": ["AY", "ER"], "aU": ["AW"], "aU@": ["AW", "ER"], "oU": ["OW"], "OI": ["OY"], "o": ["OW"],
    "e": ["EH"], "IR": ["IH", "R"], "VR": ["ER"], "0r": ["AA", "R"], "@r": ["ER"], "ar": ["AA", "R"],
}

# event names that are markers, not sounds: the previous phone runs on over them
SKIP = {";"}

# en-us with its voice variants (different formant scalings, breathiness, Klatt synthesis). Other
# English accents were tried and left out: their vowels do not map cleanly onto ARPAbet.
VARIANTS = ("m1 m2 m3 m4 m5 m6 m7 m8 f1 f2 f3 f4 f5 klatt klatt2 klatt3 klatt4 klatt6 Alex Andy "
            "Annie adam anika aunty belinda benjamin caleb david ed edward grandma grandpa john linda "
            "max michel norbert paul quincy rob robert shelby steph travis victor zac iven Mike").split()
VOICES = ["en-us"] + ["en-us+%s" % v for v in VARIANTS]


class Event(ctypes.Structure):
    _fields_ = [("type", ctypes.c_int), ("unique_identifier", ctypes.c_uint),
                ("text_position", ctypes.c_int), ("length", ctypes.c_int),
                ("audio_position", ctypes.c_int), ("sample", ctypes.c_int),
                ("user_data", ctypes.c_void_p), ("id", ctypes.c_char * 8)]


CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int,
                            ctypes.POINTER(Event))
EVENT_PHONEME = 7
AUDIO_OUTPUT_SYNCHRONOUS = 2
INIT_PHONEME_EVENTS_DONT_EXIT = 0x8001
POS_CHARACTER = 1
ENDPAUSE = 0x1000
# phoneme input in [[ ]] (the fillers); without it espeak-ng reads the brackets' letters aloud
PHONEMES = 0x100
RATE, VOLUME, PITCH, RANGE = 1, 2, 3, 4


def sentence(rng):
    words = [rng.choice(WORDS) for _ in range(rng.randint(3, 12))]
    text = ""
    for i, w in enumerate(words):
        text += ("" if i == 0 else " ") + w
        if i + 1 < len(words) and rng.random() < 0.08:
            text += ","
    return text[0].upper() + text[1:] + rng.choice([".", ".", ".", "?", "!"])


def append_segment(rows, start, stop, name, table, unknown):
    """Appends a synthesizer segment [start, stop) as label rows: its phones from `table`
    (one segment may be several phones, which share it evenly), or sil when `table` has no entry
    (counted in `unknown`)."""
    phones = table.get(name)
    if phones is None:
        unknown[name] = unknown.get(name, 0) + 1
        phones = ["sil"]
    step = (stop - start) / len(phones)
    for j, ph in enumerate(phones):
        rows.append((start + j * step, start + (j + 1) * step, ph))


def write_labels(out, ident, rows, voice, text):
    """Writes ident.phones.tsv and ident.txt next to ident.wav; returns the manifest line."""
    with open(os.path.join(out, ident + ".phones.tsv"), "w") as f:
        for a, b, ph in rows:
            f.write("%.4f\t%.4f\t%s\n" % (a, b, ph))
    with open(os.path.join(out, ident + ".txt"), "w") as f:
        f.write("%s\t%s\n" % (voice, text))
    return "%s\t%s.phones.tsv\t%s.wav\t%s" % (ident, ident, ident, voice)


def write_manifest(out, lines, source, seed):
    """Writes OUT/train.manifest from the lines of write_labels."""
    with open(os.path.join(out, "train.manifest"), "w") as f:
        f.write("# id\tphones.tsv\taudio.wav\tvoice  (%s, seed %d)\n" % (source, seed))
        f.write("\n".join(lines) + "\n")


# Filled pauses as phoneme input: as espeak-ng speaks the word, and hummed (a long final nasal).
FILLERS = {"um": "[['Vm]]", "hmm": "[[h'@m]]", "erm": "[['3:m]]", "uh": "[['V]]"}
HUMMED = {"um": "[['Vmmmm]]", "hmm": "[[h'@mmmm]]", "erm": "[['3:mmmm]]", "uh": "[['V:]]"}


def add_fillers(rng, text, hummed):
    """Inserts one or two filled pauses between words: (script text, text spoken)."""
    words = text.split()
    script, spoken = list(words), list(words)
    for _ in range(rng.randint(1, 2)):
        at = rng.randint(0, len(script))
        f = rng.choice(["um", "um", "hmm", "erm", "uh"])
        script.insert(at, f + ",")
        spoken.insert(at, (HUMMED if hummed else FILLERS)[f] + ",")
    return " ".join(script), " ".join(spoken)


def spontaneous(rng, text, fillers=FILLERS):
    """What a speaker says for the script `text`: (parts to speak, with a long pause between
    consecutive parts). Fillers (spelled as `fillers` says), repetitions and false starts are
    spoken, never scripted."""
    words = text.split()
    spoken = []
    for i, w in enumerate(words):
        if i > 0 and rng.random() < 0.08:
            spoken.append(fillers[rng.choice(["um", "uh", "erm", "hmm"])] + ",")
        bare = w.strip(",.?!").lower()
        r = rng.random()
        if r < 0.05 and bare:
            spoken.append(bare)  # a repeated word
        elif r < 0.08 and len(bare) > 3:
            spoken.append(bare[: len(bare) // 2] + ",")  # a false start, cut off
        spoken.append(w)
    cut = rng.randint(1, len(spoken) - 1) if len(spoken) > 3 and rng.random() < 0.7 else None
    if cut is None:
        return [" ".join(spoken)]
    return [" ".join(spoken[:cut]), " ".join(spoken[cut:])]


def main():
    args = sys.argv[1:]
    if not args or args[0].startswith("-"):
        print(__doc__)
        sys.exit(2)
    out = args[0]
    count = int(args[args.index("--count") + 1]) if "--count" in args else 1200
    seed = int(args[args.index("--seed") + 1]) if "--seed" in args else 1
    fillers = "--fillers" in args
    spont = "--spontaneous" in args
    scripts = []
    os.makedirs(out, exist_ok=True)
    lib = ctypes.CDLL("libespeak-ng.so.1")
    rate = lib.espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, None, INIT_PHONEME_EVENTS_DONT_EXIT)
    if rate <= 0:
        sys.exit("espeak-ng failed to initialise (install the Debian package espeak-ng)")
    state = {"samples": [], "events": []}

    def on_synth(wav, n, events):
        if wav and n > 0:
            state["samples"].extend(wav[:n])
        i = 0
        while events[i].type != 0:
            e = events[i]
            if e.type == EVENT_PHONEME:
                state["events"].append((e.sample, e.id.decode("utf-8", "replace")))
            i += 1
        return 0

    callback = CALLBACK(on_synth)
    lib.espeak_SetSynthCallback(callback)
    rng = random.Random(seed)
    unknown = {}
    manifest = []
    for u in range(count):
        voice = rng.choice(VOICES)
        lib.espeak_SetVoiceByName(voice.encode())
        lib.espeak_SetParameter(RATE, rng.randint(120, 250), 0)
        lib.espeak_SetParameter(PITCH, rng.randint(15, 85), 0)
        lib.espeak_SetParameter(RANGE, rng.randint(10, 90), 0)
        text = " ".join(sentence(rng) for _ in range(rng.randint(1, 3)))
        parts = [text]
        if fillers:
            text, spoken = add_fillers(rng, text, u % 2 == 1)
            parts = [spoken]
        if spont:
            parts = spontaneous(rng, text)
        samples, events = [], []
        gaps = [0.0] + [rng.uniform(0.6, 2.5) for _ in parts[1:]]
        lead = rng.uniform(0.0, 3.0) if spont else 0.0
        for part, gap in zip(parts, gaps):
            pad = int(((lead if not samples else 0.0) + gap) * rate)
            if pad:
                events.append((len(samples), "_"))
                samples.extend([0] * pad)
            state["samples"], state["events"] = [], []
            data = part.encode()
            lib.espeak_Synth(data, len(data) + 1, 0, POS_CHARACTER, 0, ENDPAUSE | PHONEMES, None, None)
            lib.espeak_Synchronize()
            events.extend((at + len(samples), name) for at, name in state["events"])
            samples.extend(state["samples"])
        if spont:
            events.append((len(samples), "_"))
            samples.extend([0] * int(rng.uniform(0.0, 3.0) * rate))
            gain = 10 ** (-rng.uniform(0.0, 30.0) / 20)
            samples = [int(round(x * gain)) for x in samples]
            scripts.append("u%05d\t%s" % (u, text))
        end = len(samples) / rate
        rows = []
        events = [e for e in events if e[1] not in SKIP]
        for k, (start_sample, name) in enumerate(events):
            start = start_sample / rate
            stop = events[k + 1][0] / rate if k + 1 < len(events) else end
            if stop <= start or name in SKIP:
                continue
            append_segment(rows, start, stop, name, PHONES, unknown)
        if rows and rows[0][0] > 0:
            rows.insert(0, (0.0, rows[0][0], "sil"))
        ident = "u%05d" % u
        with wave.open(os.path.join(out, ident + ".wav"), "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(rate)
            w.writeframes(b"".join(int(s).to_bytes(2, "little", signed=True) for s in samples))
        manifest.append(write_labels(out, ident, rows, voice, text))
    write_manifest(out, manifest, "espeak-ng corpus", seed)
    if spont:
        with open(os.path.join(out, "transcripts.tsv"), "w") as f:
            f.write("\n".join(scripts) + "\n")
    if unknown:
        print("unmapped espeak phonemes (labelled sil):", unknown, file=sys.stderr)
    print("wrote %d utterances to %s" % (count, out))


if __name__ == "__main__":
    main()
