#!/usr/bin/env python3
"""Build a lip-sync pronouncing dictionary asset for a language other than English from a gruut
language package (PyPI `gruut-lang-XX`, MIT; its lexicon is built from Wiktionary, CC BY-SA).

usage: build_lexicon_gruut.py LEXICON.db LANG OUT.bin [--report REPORT.txt]

LEXICON.db is the package's `gruut_lang_XX/lexicon.db` (`pip download --no-deps gruut-lang-fr`
and untar it; not the `espeak/` one, which is espeak-ng output). LANG is the BCP-47 primary tag.

Pronunciations are gruut's IPA phonemes, split into the phones of the project's inventory
(`assets/lipsync/ipa_phones.tsv`, longest match first, stress and length marks removed); a word
with a phone the inventory lacks is reported and skipped. Letters are the word's lower-case
letters in Latin-1 (œ and æ are written oe and ae); words with other characters are skipped.

The letter-to-sound rules are learned as in `build_lexicon.py` (letter-to-phone alignment by hard
EM, then nested context windows), on at most 150,000 training words. Words whose FNV-1a hash is 0
modulo 20 never train the rules (the Rust tests and this report measure them); words at 1 modulo
20 choose the minimum count. To keep the asset small the dictionary then stores only the words
the rules get wrong, plus every held-back word and every word with an apostrophe or hyphen: a word the dictionary lacks is read by the rules,
which give every omitted word its lexicon pronunciation exactly.

OUT.bin (read by `src/lipsync/lexicon.rs`) holds, after the magic `LSYNLEX2`: a u8 alphabet size
and the alphabet's Latin-1 bytes; a u8 phone count and per phone a u8 length and its IPA symbol
(UTF-8); then the body of `build_lexicon.py`'s format with each phone byte an index into that
phone table (no stress), and rule windows in Latin-1 bytes. Deterministic; standard library only.
"""
import os
import sqlite3
import sys
import unicodedata

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import build_lexicon as base  # noqa: E402

MARKS = dict.fromkeys(map(ord, "ˈˌː\u032f\u0361'"), None)
MAX_TRAIN = 150_000


def read_inventory():
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "assets", "lipsync", "ipa_phones.tsv")
    table = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            ipa, arpabet, _ = line.rstrip("\n").split("\t")
            table[ipa] = arpabet
    return table


def split_phones(text, inventory):
    """gruut's space-separated phonemes as inventory phones; None when one is unknown."""
    out = []
    longest = max(len(k) for k in inventory)
    for token in unicodedata.normalize("NFC", text).split():
        token = token.translate(MARKS)
        i = 0
        while i < len(token):
            for n in range(min(longest, len(token) - i), 0, -1):
                if token[i:i + n] in inventory:
                    out.append(token[i:i + n])
                    i += n
                    break
            else:
                return None, token[i:]
    return out, None


def normal_word(word):
    w = word.lower().replace("œ", "oe").replace("æ", "ae").replace("’", "'")
    try:
        w.encode("latin-1")
    except UnicodeEncodeError:
        return None
    if not w or len(w) > 60 or not any(c.isalpha() for c in w):
        return None
    if not all(c.isalpha() or c in "'-" for c in w):
        return None
    return w


def main():
    args = sys.argv[1:]
    if len(args) < 3:
        print(__doc__)
        sys.exit(2)
    db, lang, out = args[:3]
    report_path = args[args.index("--report") + 1] if "--report" in args else None
    inventory = read_inventory()
    log = []

    def say(text):
        print(text)
        log.append(text)

    rows = sqlite3.connect(db).execute("select word, pron_order, phonemes from word_phonemes order by word, pron_order, id")
    words, unknown = {}, {}
    for word, _, phonemes in rows:
        w = normal_word(word)
        if w is None or w in words:
            continue
        phones, bad = split_phones(phonemes, inventory)
        if phones is None:
            unknown[bad] = unknown.get(bad, 0) + 1
            continue
        if phones:
            words[w] = tuple(phones)
    say("%s: %d words from %s (gruut, Wiktionary); skipped for phones outside the inventory: %s"
        % (lang, len(words), db, ", ".join("%s x%d" % kv for kv in sorted(unknown.items(), key=lambda kv: -kv[1])) or "none"))
    train, val, test = [], [], []
    for w in sorted(words):
        letters = base.letters_of(w)
        if not letters:
            continue
        pair = (letters, words[w])
        bucket = base.fnv1a(w) % base.HOLD
        (test if bucket == 0 else val if bucket == 1 else train).append(pair)
    if len(train) > MAX_TRAIN:
        # a deterministic spread over the alphabet, not the first words in order
        step = len(train) / MAX_TRAIN
        train = [train[int(i * step)] for i in range(MAX_TRAIN)]
    aligned = base.train_alignment(train + val)
    aligned_train = aligned[:len(train)]
    best = None
    for min_count in (1, 2, 3, 5):
        rules = base.train_rules(train, aligned_train, min_count)
        word_acc, per = base.accuracy(rules, val)
        say("min count %d: %d rules, validation word accuracy %.3f, phone error rate %.3f" % (min_count, sum(len(r) for r in rules), word_acc, per))
        if best is None or word_acc > best[1] + 0.002:
            best = (min_count, word_acc)
    rules = base.train_rules(train + val, aligned, best[0])
    word_acc, per = base.accuracy(rules, test)
    say("chosen min count %d; held-back test words (FNV-1a %% %d == 0): %d, word accuracy %.3f, phone error rate %.3f"
        % (best[0], base.HOLD, len(test), word_acc, per))
    kept = {}
    for w, phones in words.items():
        # words with an apostrophe or hyphen stay: a script's word is split there when the
        # dictionary lacks it (l'homme), so aujourd'hui must be found whole
        if base.fnv1a(w) % base.HOLD == 0 or "'" in w or "-" in w or base.predict(rules, base.letters_of(w)) != list(phones):
            kept[w] = phones
    say("dictionary keeps %d of %d words (the rules read the other %d exactly) and every held-back word"
        % (len(kept), len(words), len(words) - len(kept)))

    used = sorted({p for ph in kept.values() for p in ph} | {p for r in rules for chunk in r.values() for p in chunk})
    phone_index = {p: i for i, p in enumerate(used)}
    alphabet = sorted({c for w in words for c in base.letters_of(w)})
    blob = bytearray(b"LSYNLEX2")
    letters = "".join(alphabet).encode("latin-1")
    blob += bytes([len(letters)]) + letters
    blob.append(len(used))
    for p in used:
        b = p.encode()
        blob += bytes([len(b)]) + b
    assert len(used) < 256
    entries = [(w.encode(), [phone_index[p] for p in ph]) for w, ph in kept.items()]
    body, output_count = base.encode_body(entries, rules, phone_index.__getitem__, lambda key: key.encode("latin-1"))
    blob += body
    with open(out + ".tmp", "wb") as f:
        f.write(blob)
    os.replace(out + ".tmp", out)
    say("wrote %s: %d bytes (%d words, %d rules, %d outputs, %d phones, alphabet %s)"
        % (out, len(blob), len(entries), sum(len(r) for r in rules), output_count, len(used), "".join(alphabet)))
    if report_path:
        with open(report_path + ".tmp", "w") as f:
            f.write("\n".join(log) + "\n")
        os.replace(report_path + ".tmp", report_path)


if __name__ == "__main__":
    main()
