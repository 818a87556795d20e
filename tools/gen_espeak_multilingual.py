#!/usr/bin/env python3
"""Generate a labelled lip-sync corpus in French, Spanish, German, Italian and Portuguese with
espeak-ng (Debian package `espeak-ng`), to choose designs for issue 19 on data that is not the
shared `speech/multilingual` set.

usage: gen_espeak_multilingual.py OUT_DIR [--count N] [--seed S] [--spontaneous] [--languages fr,es,de,it,pt]
                                  [--voice pt=pt-br] [--sentences tools/data/multilingual_sentences.tsv]

Writes OUT_DIR/mNNNNN.wav (22.05 kHz mono 16-bit), OUT_DIR/mNNNNN.phones.tsv (`start<TAB>end<TAB>
PHONE`, the ARPAbet mouth phones of `assets/lipsync/ipa_phones.tsv`, `sil` for pauses; times from
espeak-ng's phoneme events in IPA), OUT_DIR/all.manifest (`id<TAB>phones.tsv<TAB>audio.wav`) and
OUT_DIR/transcripts.tsv (`id<TAB>language<TAB>text`, what `lipsync_benchmark --transcripts`
reads). Languages take turns; each line is a random sequence of common words of its language
(the lists below, the project's own; or, with --sentences, one or two of the file's sentences,
`language<TAB>sentence` lines such as the project's tools/data/multilingual_sentences.tsv), spoken by a voice variant of that language at a random rate,
pitch and range (--languages picks some, --voice pt=pt-br another espeak-ng voice for one).
--spontaneous adds what the script omits: each language's filled pauses and a
repeated word, a long pause, leading and trailing silence, a random level (0 to -30 dB).
Deterministic for a seed and espeak-ng version; standard library and libespeak-ng.so.1 only.
"""
import ctypes
import os
import random
import re
import sys
import unicodedata
import wave

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# the espeak-ng bindings of the English generator and the inventory reader of the lexicon tool
import build_lexicon_gruut as lexicon_tool  # noqa: E402
from gen_espeak_corpus import (  # noqa: E402
    AUDIO_OUTPUT_SYNCHRONOUS, CALLBACK, ENDPAUSE, EVENT_PHONEME, INIT_PHONEME_EVENTS_DONT_EXIT, PITCH, POS_CHARACTER,
    RANGE, RATE)

WORDS = {
    "fr": """le la les un une des et mais ou donc je tu il elle nous vous ils mon ton son notre bonjour merci
    maison père mère bébé pomme pain beau belle petit grand bleu blanc vert rouge monde temps matin soir
    jour nuit ville pont bateau rue jardin fleur arbre porte fenêtre livre table chaise main bouche
    voir venir partir manger boire parler aimer prendre mettre penser vouloir pouvoir faire dire
    toujours jamais bien mal beaucoup peu très aussi encore déjà demain hier ici là-bas avec pour sans
    sous sur dans chez entre après avant pendant comme quand parce que lune soleil mer montagne""",
    "es": """el la los las un una y pero o porque yo tú él ella nosotros mi tu su hola gracias casa padre madre
    bebé manzana pan bonito bonita pequeño grande azul blanco verde rojo mundo tiempo mañana tarde noche
    día ciudad puente barco calle jardín flor árbol puerta ventana libro mesa silla mano boca ver venir
    salir comer beber hablar amar tomar poner pensar querer poder hacer decir siempre nunca bien mal
    mucho poco muy también todavía ya hoy aquí allí con para sin sobre entre después antes cuando
    luna sol mar montaña perro lobo agua fuego""",
    "de": """der die das ein eine und aber oder weil ich du er sie wir ihr mein dein sein unser hallo danke haus
    vater mutter baby apfel brot schön klein groß blau weiß grün rot welt zeit morgen abend tag nacht stadt
    brücke boot straße garten blume baum tür fenster buch tisch stuhl hand mund sehen kommen gehen essen
    trinken sprechen lieben nehmen stellen denken wollen können machen sagen immer nie gut schlecht viel
    wenig sehr auch noch schon heute hier dort mit für ohne über unter zwischen nach vor wenn mond sonne
    meer berg wasser feuer müde früh""",
    "it": """il lo la gli le un una e ma o perché io tu lui lei noi voi mio tuo suo nostro ciao grazie casa padre
    madre bambino mela pane bello bella piccolo grande blu bianco verde rosso mondo tempo mattina sera
    giorno notte città ponte barca strada giardino fiore albero porta finestra libro tavolo sedia mano
    bocca vedere venire partire mangiare bere parlare amare prendere mettere pensare volere potere fare
    dire sempre mai bene male molto poco anche ancora già oggi qui là con per senza sopra sotto tra dopo
    prima quando luna sole mare montagna acqua fuoco pizza figlio""",
    "pt": """o a os as um uma e mas ou porque eu tu ele ela nós vós meu teu seu nosso olá obrigado casa pai mãe
    bebê maçã pão bonito bonita pequeno grande azul branco verde vermelho mundo tempo manhã tarde noite
    dia cidade ponte barco rua jardim flor árvore porta janela livro mesa cadeira mão boca ver vir partir
    comer beber falar amar tomar pôr pensar querer poder fazer dizer sempre nunca bem mal muito pouco
    também ainda já hoje aqui ali com para sem sobre entre depois antes quando lua sol mar montanha
    água fogo coisa""",
}
FILLERS = {"fr": ["euh", "hum"], "es": ["eh", "em"], "de": ["äh", "ähm"], "it": ["ehm", "eh"], "pt": ["hã", "eh"]}
VARIANTS = ["", "+m1", "+m3", "+m5", "+m7", "+f1", "+f2", "+f4", "+klatt", "+klatt3", "+Andy", "+anika", "+robert", "+steph"]
VOICE = {"fr": "fr", "es": "es", "de": "de", "it": "it", "pt": "pt"}
MARKS = dict.fromkeys(map(ord, "ˈˌː\u032f\u0361"), None)


# Only the initialisation differs from the English generator's: phoneme events in IPA.
INIT = INIT_PHONEME_EVENTS_DONT_EXIT | 0x0002


def read_inventory():
    """The inventory as IPA -> ARPAbet mouth phones (none for `-`). The tap's DX is written D:
    the scorer's ARPAbet (CMUdict's 39) has no tap, D is the phone its mouth shows, and the
    acoustic models were trained on labels written so."""
    return {
        ipa: [] if arpabet == "-" else ["D" if p == "DX" else p for p in arpabet.split()]
        for ipa, arpabet in lexicon_tool.read_inventory().items()
    }


def mouth_phones(name, inventory, unknown):
    """espeak-ng's IPA for one phoneme event as ARPAbet mouth phones (longest match)."""
    # language switches such as "(en)" and syllable hyphens are not phones
    text = re.sub(r"\([a-z-]+\)", "", unicodedata.normalize("NFC", name)).translate(MARKS).replace("-", "").strip()
    out, i = [], 0
    longest = max(len(k) for k in inventory)
    while i < len(text):
        for n in range(min(longest, len(text) - i), 0, -1):
            if text[i:i + n] in inventory:
                out.extend(inventory[text[i:i + n]])
                i += n
                break
        else:
            unknown[text[i]] = unknown.get(text[i], 0) + 1
            i += 1
    return out


PAUSES = ("_", "", "_:", "_!", "||", "|")


def phone_rows(events, end, rate, inventory, unknown):
    """espeak-ng's phoneme events (`(sample, IPA name)`) as `(start, end, ARPAbet phone)` rows in
    seconds, `sil` for pauses (merged), a phone-less event (a glottal stop) lengthening the one
    before it."""
    rows = []
    for k, (at, name) in enumerate(events):
        start = at / rate
        stop = events[k + 1][0] / rate if k + 1 < len(events) else end
        if stop <= start:
            continue
        phones = ["sil"] if name.strip() in PAUSES else mouth_phones(name, inventory, unknown)
        if not phones:
            if rows:
                rows[-1] = (rows[-1][0], stop, rows[-1][2])  # the glottal stop: the previous phone goes on
            continue
        step = (stop - start) / len(phones)
        for j, p in enumerate(phones):
            s, e = start + j * step, start + (j + 1) * step
            if rows and rows[-1][2] == p == "sil":
                rows[-1] = (rows[-1][0], e, p)
            else:
                rows.append((s, e, p))
    return rows


def main():
    args = sys.argv[1:]
    if not args or args[0].startswith("-"):
        print(__doc__)
        sys.exit(2)
    out = args[0]
    count = int(args[args.index("--count") + 1]) if "--count" in args else 100
    seed = int(args[args.index("--seed") + 1]) if "--seed" in args else 1
    spont = "--spontaneous" in args
    chosen = args[args.index("--languages") + 1].split(",") if "--languages" in args else sorted(WORDS)
    voices = dict(VOICE)
    for i, a in enumerate(args):
        if a == "--voice":
            lang, _, voice = args[i + 1].partition("=")
            voices[lang] = voice
    # --sentences FILE: whole sentences (`language<TAB>sentence` lines) instead of word strings
    sentences = {}
    if "--sentences" in args:
        for line in open(args[args.index("--sentences") + 1], encoding="utf-8"):
            if line.strip() and not line.startswith("#"):
                lang, _, sentence = line.rstrip("\n").partition("\t")
                sentences.setdefault(lang, []).append(sentence)
    os.makedirs(out, exist_ok=True)
    inventory = read_inventory()
    lib = ctypes.CDLL("libespeak-ng.so.1")
    rate = lib.espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, None, INIT)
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
    languages = [l for l in sorted(WORDS) if l in chosen]
    words = {l: WORDS[l].split() for l in languages}
    unknown, manifest, scripts = {}, [], []
    for u in range(count):
        lang = languages[u % len(languages)]
        voice = voices[lang] + rng.choice(VARIANTS)
        lib.espeak_SetVoiceByName(voice.encode())
        lib.espeak_SetParameter(RATE, rng.randint(120, 230), 0)
        lib.espeak_SetParameter(PITCH, rng.randint(15, 85), 0)
        lib.espeak_SetParameter(RANGE, rng.randint(10, 90), 0)
        script = []
        if sentences:
            script = rng.sample(sentences[lang], rng.randint(1, 2))
        else:
            for _ in range(rng.randint(1, 3)):
                sentence = [rng.choice(words[lang]) for _ in range(rng.randint(4, 10))]
                script.append(" ".join(sentence).capitalize() + rng.choice([".", ".", "!", "?"]))
        text = " ".join(script)
        parts = [text]
        if spont:
            tokens = text.split()
            for _ in range(rng.randint(1, 2)):
                k = rng.randint(1, len(tokens) - 1)
                tokens.insert(k, rng.choice(FILLERS[lang]) + ",")
            k = rng.randint(0, len(tokens) - 1)
            if not tokens[k].endswith(","):
                tokens.insert(k, tokens[k].strip(".!?"))
            cut = rng.randint(1, len(tokens) - 1)
            parts = [" ".join(tokens[:cut]), " ".join(tokens[cut:])]
        samples, events = [], []
        gaps = [0.0] + [rng.uniform(0.6, 2.0) for _ in parts[1:]]
        lead = rng.uniform(0.0, 2.0) if spont else 0.0
        for part, gap in zip(parts, gaps):
            pad = int(((lead if not samples else 0.0) + gap) * rate)
            if pad:
                events.append((len(samples), "_"))
                samples.extend([0] * pad)
            state["samples"], state["events"] = [], []
            data = part.encode()
            lib.espeak_Synth(data, len(data) + 1, 0, POS_CHARACTER, 0, ENDPAUSE, None, None)
            lib.espeak_Synchronize()
            events.extend((at + len(samples), name) for at, name in state["events"])
            samples.extend(state["samples"])
        if spont:
            events.append((len(samples), "_"))
            samples.extend([0] * int(rng.uniform(0.0, 2.0) * rate))
            gain = 10 ** (-rng.uniform(0.0, 30.0) / 20)
            samples = [int(round(x * gain)) for x in samples]
        end = len(samples) / rate
        rows = phone_rows(events, end, rate, inventory, unknown)
        if rows and rows[0][0] > 0:
            rows.insert(0, (0.0, rows[0][0], "sil"))
        ident = "m%05d" % u
        with wave.open(os.path.join(out, ident + ".wav"), "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(rate)
            w.writeframes(b"".join(int(s).to_bytes(2, "little", signed=True) for s in samples))
        with open(os.path.join(out, ident + ".phones.tsv"), "w") as f:
            f.write("".join("%.4f\t%.4f\t%s\n" % r for r in rows))
        manifest.append("%s\t%s.phones.tsv\t%s.wav\tmultilingual:%s" % (ident, ident, ident, voice))
        scripts.append("%s\t%s\t%s" % (ident, lang, text))
    with open(os.path.join(out, "all.manifest"), "w") as f:
        f.write("# espeak-ng multilingual corpus, seed %d (tools/gen_espeak_multilingual.py)\n" % seed + "\n".join(manifest) + "\n")
    with open(os.path.join(out, "transcripts.tsv"), "w") as f:
        f.write("# id\tlanguage\ttext\n" + "\n".join(scripts) + "\n")
    if unknown:
        print("IPA symbols outside the inventory (skipped):", unknown, file=sys.stderr)
    print("wrote %d utterances to %s" % (count, out))


if __name__ == "__main__":
    main()
