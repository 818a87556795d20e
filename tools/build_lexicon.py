#!/usr/bin/env python3
"""Build the lip-sync pronouncing dictionary asset from CMUdict (BSD-2-Clause, Carnegie Mellon
University).

usage: build_lexicon.py CMUDICT OUT.bin [--report REPORT.txt]

CMUDICT is either the npm package `cmu-pronouncing-dictionary` 3.0.0's `index.js` (lines
`"word": "PH PH",`; `npm pack cmu-pronouncing-dictionary@3.0.0` and untar it) or a plain
`cmudict.dict` (`word PH PH` lines). Only the first pronunciation of each word is kept.

OUT.bin (read by `src/lipsync/lexicon.rs`) holds, after the magic `LSYNLEX1`:
  1. the dictionary: u32 entry count, then per entry (sorted by word bytes) a u8 prefix length
     shared with the previous word, a u8 suffix length, the suffix, a u8 phone count and one byte
     per phone: ARPAbet index * 4 + stress (0, 1, 2; 3 = none);
  2. letter-to-sound rules learned from the dictionary: u8 output count, outputs (u8 phone count,
     phone bytes; count 0 = silent letter), u8 level count, then per level a u8 left and right
     context width, u32 rule count and sorted rules (the context window as width bytes, '#' for the
     word's edge, then a u8 output index).

Letter-to-sound training: every word is aligned letter by letter to its phones (each letter makes
0, 1 or 2 phones; hard EM from co-occurrence counts), then for each letter the most frequent
output is counted in nested context windows (the letter, then one more letter right, one more
left, ...). A window is stored only when its output differs from the next smaller window's, so
prediction takes the widest stored window. Stress is not predicted.

Words whose FNV-1a hash is 0 modulo 20 are held back from training (the Rust tests measure the
rules on them); words at 1 modulo 20 choose the minimum count of a stored window, then train too.
Deterministic; standard library only.
"""
import struct
import sys

PHONES = ("AA AE AH AO AW AY B CH D DH EH ER EY F G HH IH IY JH K L M N NG OW OY P R S SH T TH UH UW "
          "V W Y Z ZH").split()
PHONE_INDEX = {p: i for i, p in enumerate(PHONES)}
# nested context windows (left, right) around the letter, narrow to wide
LEVELS = [(0, 0), (0, 1), (1, 1), (1, 2), (2, 2), (2, 3), (3, 3), (3, 4), (4, 4)]
HOLD = 20


def fnv1a(word):
    h = 0xCBF29CE484222325
    for b in word.encode():
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def read_dictionary(path):
    words = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if line.startswith('"'):
                # npm index.js: "word": "PH PH",
                try:
                    word, _, rest = line[1:].partition('": "')
                    phones = rest.rstrip(',').rstrip('"')
                except ValueError:
                    continue
            elif line and not line.startswith((";", "/", "export", "}")):
                word, _, phones = line.partition(" ")
                phones = phones.split("#")[0]
            else:
                continue
            if "(" in word or not word or len(word) > 60:
                continue
            if not all(c.isascii() and (c.isalpha() or c in "'.-") for c in word):
                continue
            codes = []
            for ph in phones.split():
                stress = 3
                if ph[-1].isdigit():
                    stress, ph = int(ph[-1]), ph[:-1]
                if ph not in PHONE_INDEX:
                    codes = None
                    break
                codes.append(PHONE_INDEX[ph] * 4 + stress)
            if codes and word.lower() not in words:
                words[word.lower()] = codes
    return words


def letters_of(word):
    return [c for c in word if c.isalpha()]


def align(letters, phones, score):
    """Best split of `phones` over `letters` (each letter 0, 1 or 2 phones) under log-scores."""
    n, m = len(letters), len(phones)
    NEG = -1e18
    best = [[NEG] * (m + 1) for _ in range(n + 1)]
    back = [[0] * (m + 1) for _ in range(n + 1)]
    best[0][0] = 0.0
    for i in range(n):
        row, nxt, nback = best[i], best[i + 1], back[i + 1]
        letter = letters[i]
        for j in range(m + 1):
            base = row[j]
            if base <= NEG:
                continue
            for k in (0, 1, 2):
                if j + k > m:
                    break
                s = base + score(letter, tuple(phones[j:j + k]))
                if s > nxt[j + k]:
                    nxt[j + k] = s
                    nback[j + k] = k
    if best[n][m] <= NEG:
        return None
    out, j = [], m
    for i in range(n, 0, -1):
        k = back[i][j]
        out.append(tuple(phones[j - k:j]))
        j -= k
    return out[::-1]


def train_alignment(pairs, iterations=4):
    import math
    # start from co-occurrence: every letter with every phone of its word, plus a fixed chance of
    # silence and of two phones
    counts = {}
    for letters, phones in pairs:
        for l in set(letters):
            for p in set(phones):
                counts[(l, (p,))] = counts.get((l, (p,)), 0) + 1.0
    logp = {}

    def rebuild():
        totals = {}
        for (l, chunk), c in counts.items():
            totals[l] = totals.get(l, 0) + c
        logp.clear()
        for (l, chunk), c in counts.items():
            logp[(l, chunk)] = math.log(c / totals[l])

    rebuild()

    def score(letter, chunk):
        v = logp.get((letter, chunk))
        if v is not None:
            return v
        return -12.0 if len(chunk) == 0 else -14.0 if len(chunk) == 2 else -16.0

    aligned = []
    for _ in range(iterations):
        counts = {}
        aligned = []
        for letters, phones in pairs:
            a = align(letters, phones, score)
            aligned.append(a)
            if a is None:
                continue
            for l, chunk in zip(letters, a):
                counts[(l, chunk)] = counts.get((l, chunk), 0) + 1.0
        rebuild()
    return aligned


def window(letters, i, left, right):
    padded = ["#"] * left + letters + ["#"] * right
    return "".join(padded[i:i + left + 1 + right])


def train_rules(pairs, aligned, min_count):
    """Per level: {window: output} stored only where it differs from the narrower level."""
    counts = [dict() for _ in LEVELS]
    for (letters, _), a in zip(pairs, aligned):
        if a is None:
            continue
        for i, chunk in enumerate(a):
            for level, (left, right) in enumerate(LEVELS):
                key = window(letters, i, left, right)
                table = counts[level].setdefault(key, {})
                table[chunk] = table.get(chunk, 0) + 1
    rules = []
    for level, table in enumerate(counts):
        stored = {}
        for key, outs in table.items():
            total = sum(outs.values())
            if level > 0 and total < min_count:
                continue
            best = max(sorted(outs), key=lambda c: outs[c])
            parent = predict_levels(rules, key_parent(key, level))
            if level == 0 or best != parent:
                stored[key] = best
        rules.append(stored)
    return rules


def key_parent(key, level):
    """The window of the next narrower level inside `key` (None at level 0)."""
    if level == 0:
        return None
    left, right = LEVELS[level]
    pl, pr = LEVELS[level - 1]
    return key[left - pl:left + 1 + pr]


def predict_levels(rules, key_at_top):
    """Output for a window given at level len(rules) - 1 ... walks down to the widest stored."""
    if key_at_top is None:
        return None
    level = len(rules) - 1
    key = key_at_top
    while level >= 0:
        if key in rules[level]:
            return rules[level][key]
        key = key_parent(key, level)
        level -= 1
    return ()


def predict(rules, letters):
    out = []
    top = len(rules) - 1
    left, right = LEVELS[top]
    for i in range(len(letters)):
        out.extend(predict_levels(rules, window(letters, i, left, right)))
    return out


def edit_distance(a, b):
    prev = list(range(len(b) + 1))
    for i, x in enumerate(a, 1):
        cur = [i]
        for j, y in enumerate(b, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (x != y)))
        prev = cur
    return prev[-1]


def accuracy(rules, pairs):
    words = errors = phones = 0
    for letters, truth in pairs:
        guess = predict(rules, letters)
        words += guess == list(truth)
        errors += edit_distance(guess, list(truth))
        phones += len(truth)
    return words / max(1, len(pairs)), errors / max(1, phones)


def encode_body(entries, rules, phone_byte, key_bytes):
    """The dictionary and rule sections of the asset (after the magic and any header): `entries`
    (word bytes, phone codes), sorted and front-coded; the rules' outputs with `phone_byte` per
    phone and their windows as `key_bytes(key)`. Returns the bytes and the output count."""
    blob = bytearray(struct.pack("<I", len(entries)))
    previous = b""
    for word, codes in sorted(entries):
        shared = 0
        while shared < min(len(word), len(previous), 255) and word[shared] == previous[shared]:
            shared += 1
        suffix = word[shared:]
        blob += bytes([shared, len(suffix)]) + suffix + bytes([len(codes)]) + bytes(codes)
        previous = word
    outputs = sorted({chunk for r in rules for chunk in r.values()}, key=lambda c: (len(c), c))
    output_index = {c: i for i, c in enumerate(outputs)}
    assert len(outputs) < 256
    blob.append(len(outputs))
    for chunk in outputs:
        blob.append(len(chunk))
        blob += bytes(phone_byte(p) for p in chunk)
    blob.append(len(LEVELS))
    for (left, right), table in zip(LEVELS, rules):
        blob += bytes([left, right]) + struct.pack("<I", len(table))
        for key in sorted(table, key=key_bytes):
            blob += key_bytes(key) + bytes([output_index[table[key]]])
    return blob, len(outputs)


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        print(__doc__)
        sys.exit(2)
    source, out = args[0], args[1]
    report_path = args[args.index("--report") + 1] if "--report" in args else None
    words = read_dictionary(source)
    log = []

    def say(text):
        print(text)
        log.append(text)

    say("dictionary: %d words from %s" % (len(words), source))
    stressless = {w: tuple(PHONES[c // 4] for c in codes) for w, codes in words.items()}
    train, val, test = [], [], []
    for w in sorted(words):
        letters = letters_of(w)
        if not letters or "." in w:
            continue  # abbreviations spelt with dots are read letter by letter, not by rules
        pair = (letters, stressless[w])
        bucket = fnv1a(w) % HOLD
        (test if bucket == 0 else val if bucket == 1 else train).append(pair)
    aligned = train_alignment(train + val)
    aligned_train, aligned_all = aligned[:len(train)], aligned
    best = None
    for min_count in (1, 2, 3, 5):
        rules = train_rules(train, aligned_train, min_count)
        word_acc, per = accuracy(rules, val)
        size = sum(len(r) for r in rules)
        say("min count %d: %d rules, validation word accuracy %.3f, phone error rate %.3f" % (min_count, size, word_acc, per))
        if best is None or word_acc > best[1] + 0.002:
            best = (min_count, word_acc)
    rules = train_rules(train + val, aligned_all, best[0])
    word_acc, per = accuracy(rules, test)
    say("chosen min count %d; held-back test words (FNV-1a %% %d == 0): %d, word accuracy %.3f, phone error rate %.3f"
        % (best[0], HOLD, len(test), word_acc, per))

    entries = [(w.encode(), codes) for w, codes in words.items()]
    body, output_count = encode_body(entries, rules, lambda p: PHONE_INDEX[p] * 4 + 3, str.encode)
    blob = bytearray(b"LSYNLEX1") + body
    with open(out + ".tmp", "wb") as f:
        f.write(blob)
    import os
    os.replace(out + ".tmp", out)
    say("wrote %s: %d bytes (%d words, %d rules, %d outputs)" % (out, len(blob), len(entries), sum(len(r) for r in rules), output_count))
    if report_path:
        with open(report_path, "w") as f:
            f.write("\n".join(log) + "\n")


if __name__ == "__main__":
    main()
