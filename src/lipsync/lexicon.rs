//! Words to phones: the pronouncing dictionaries (English: CMUdict, `assets/lipsync/cmudict.bin`,
//! built by `tools/build_lexicon.py`; French, Spanish, German, Italian and Portuguese: gruut's
//! Wiktionary lexicons in IPA, `assets/lipsync/lexicon_XX.bin`, built by
//! `tools/build_lexicon_gruut.py`) and letter-to-sound rules learned from each for words it
//! lacks. The IPA dictionaries' phones become ARPAbet mouth phones through [`super::ipa`]; they
//! store only the words their rules read wrongly (and the held-back test words), since the rules
//! read every other word of the source lexicon exactly. May import `ipa`, `phones` and
//! `language`.
//!
//! The asset is decoded once into three flat arrays (word bytes, phone bytes, entry offsets;
//! about 2 MB) and looked up by binary search. The rules predict, for each letter, the output
//! (zero, one or two phones) of the widest context window around it that the training data
//! stored; they do not predict stress.

use std::sync::OnceLock;

use super::language::Language;
use super::phones::Phone;

/// A dictionary asset that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LexiconError {
    /// Not a dictionary file.
    #[error("not a pronouncing dictionary file (bad magic); expected one written by tools/build_lexicon.py")]
    BadMagic,
    /// The file ends early or holds an impossible value.
    #[error("pronouncing dictionary file is corrupt at byte {0}; rebuild it with tools/build_lexicon.py")]
    Corrupt(usize),
    /// An IPA dictionary names a phone the inventory (`assets/lipsync/ipa_phones.tsv`) lacks.
    #[error("pronouncing dictionary file uses the phone {0:?}, which assets/lipsync/ipa_phones.tsv does not list; add it there or rebuild the dictionary")]
    UnknownPhone(String),
}

#[derive(Clone, Copy, Debug)]
struct Entry {
    word: u32,
    word_len: u8,
    phones: u32,
    phone_len: u8,
}

/// One context width of the letter-to-sound rules: fixed-width windows, sorted, each with an
/// output index.
#[derive(Clone, Debug)]
struct RuleLevel {
    left: usize,
    right: usize,
    keys: Vec<u8>,
    outputs: Vec<u8>,
}

impl RuleLevel {
    fn width(&self) -> usize {
        self.left + 1 + self.right
    }

    fn find(&self, key: &[u8]) -> Option<u8> {
        let w = self.width();
        let n = self.outputs.len();
        let (mut lo, mut hi) = (0, n);
        while lo < hi {
            let mid = (lo + hi) / 2;
            match self.keys[mid * w..(mid + 1) * w].cmp(key) {
                std::cmp::Ordering::Less => lo = mid + 1,
                std::cmp::Ordering::Greater => hi = mid,
                std::cmp::Ordering::Equal => return Some(self.outputs[mid]),
            }
        }
        None
    }
}

/// The pronouncing dictionary with its letter-to-sound rules.
#[derive(Clone, Debug)]
pub struct Lexicon {
    words: Vec<u8>,
    phones: Vec<Phone>,
    entries: Vec<Entry>,
    rule_outputs: Vec<Vec<Phone>>,
    levels: Vec<RuleLevel>,
    /// Which Latin-1 letters the rules read (others are skipped).
    alphabet: [bool; 256],
    /// An IPA dictionary: a phone repeated within a word is one (see [`collapse_repeats`]).
    ipa: bool,
}

/// Joins runs of one mouth phone in `phones[from..]`: a geminate (Italian `pizza`, t t͡s) or two
/// IPA phones with one mouth is one longer phone on the lips, and the alignment's minimum
/// duration per phone would otherwise ask twice the time of it.
fn collapse_repeats(phones: &mut Vec<Phone>, from: usize) {
    let mut kept = from;
    for i in from..phones.len() {
        if kept == from || phones[i] != phones[kept - 1] {
            phones[kept] = phones[i];
            kept += 1;
        }
    }
    phones.truncate(kept);
}

const MAGIC: &[u8; 8] = b"LSYNLEX1";
const MAGIC_IPA: &[u8; 8] = b"LSYNLEX2";
const BUILTIN: &[u8] = include_bytes!("../../assets/lipsync/cmudict.bin");
const BUILTIN_FR: &[u8] = include_bytes!("../../assets/lipsync/lexicon_fr.bin");
const BUILTIN_ES: &[u8] = include_bytes!("../../assets/lipsync/lexicon_es.bin");
const BUILTIN_DE: &[u8] = include_bytes!("../../assets/lipsync/lexicon_de.bin");
const BUILTIN_IT: &[u8] = include_bytes!("../../assets/lipsync/lexicon_it.bin");
const BUILTIN_PT: &[u8] = include_bytes!("../../assets/lipsync/lexicon_pt.bin");

/// Where a word's phones came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhoneSource {
    /// The dictionary.
    Dictionary,
    /// The letter-to-sound rules.
    Rules,
    /// Given inline in the script.
    Given,
}

impl Lexicon {
    /// The shipped dictionary (CMUdict 126,030 words), decoded on first use (a few ms).
    pub fn builtin() -> &'static Lexicon {
        static LEXICON: OnceLock<Lexicon> = OnceLock::new();
        // The shipped bytes are checked by a unit test; failing here would be a build defect.
        LEXICON.get_or_init(|| Lexicon::from_bytes(BUILTIN).expect("the built-in pronouncing dictionary is valid"))
    }

    /// The shipped dictionary of `language`, decoded on first use.
    pub fn of(language: Language) -> &'static Lexicon {
        static LEXICONS: [OnceLock<Lexicon>; 5] = [const { OnceLock::new() }; 5];
        let (slot, bytes) = match language {
            Language::English => return Lexicon::builtin(),
            Language::French => (0, BUILTIN_FR),
            Language::Spanish => (1, BUILTIN_ES),
            Language::German => (2, BUILTIN_DE),
            Language::Italian => (3, BUILTIN_IT),
            Language::Portuguese | Language::BrazilianPortuguese => (4, BUILTIN_PT),
        };
        // The shipped bytes are checked by a unit test; failing here would be a build defect.
        LEXICONS[slot].get_or_init(|| Lexicon::from_bytes(bytes).expect("a built-in pronouncing dictionary is valid"))
    }

    /// Decodes the asset formats of `tools/build_lexicon.py` (ARPAbet) and
    /// `tools/build_lexicon_gruut.py` (IPA).
    pub fn from_bytes(bytes: &[u8]) -> Result<Lexicon, LexiconError> {
        if bytes.len() < 12 || (&bytes[..8] != MAGIC && &bytes[..8] != MAGIC_IPA) {
            return Err(LexiconError::BadMagic);
        }
        let ipa = &bytes[..8] == MAGIC_IPA;
        let mut pos = 8;
        let take = |pos: &mut usize, n: usize| -> Result<&[u8], LexiconError> {
            let slice = bytes.get(*pos..*pos + n).ok_or(LexiconError::Corrupt(*pos))?;
            *pos += n;
            Ok(slice)
        };
        let u32_at = |pos: &mut usize| -> Result<usize, LexiconError> {
            let b = take(pos, 4)?;
            Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
        };
        let mut alphabet = [false; 256];
        // the IPA formats' phone table: each stored phone index as the mouth's ARPAbet phones
        let mut table: Vec<Vec<Phone>> = Vec::new();
        if ipa {
            let n = take(&mut pos, 1)?[0] as usize;
            for &letter in take(&mut pos, n)? {
                alphabet[letter as usize] = true;
            }
            let phones = take(&mut pos, 1)?[0] as usize;
            for _ in 0..phones {
                let at = pos;
                let n = take(&mut pos, 1)?[0] as usize;
                let symbol = std::str::from_utf8(take(&mut pos, n)?).map_err(|_| LexiconError::Corrupt(at))?;
                let phone = super::ipa::phone(symbol).ok_or_else(|| LexiconError::UnknownPhone(symbol.to_string()))?;
                table.push(phone.mouth.clone());
            }
        } else {
            alphabet[b'a' as usize..=b'z' as usize].fill(true);
        }
        let decode = |codes: &[u8], at: usize, out: &mut Vec<Phone>| -> Result<(), LexiconError> {
            for &code in codes {
                if ipa {
                    out.extend_from_slice(table.get(code as usize).ok_or(LexiconError::Corrupt(at))?);
                } else {
                    out.push(Phone::from_code(code).ok_or(LexiconError::Corrupt(at))?);
                }
            }
            Ok(())
        };
        let count = u32_at(&mut pos)?;
        if count > bytes.len() {
            return Err(LexiconError::Corrupt(8));
        }
        let mut words = Vec::with_capacity(bytes.len());
        let mut phones = Vec::with_capacity(bytes.len() / 2);
        let mut entries = Vec::with_capacity(count);
        let mut previous: (usize, usize) = (0, 0);
        for _ in 0..count {
            let at = pos;
            let head = take(&mut pos, 2)?;
            let (shared, suffix_len) = (head[0] as usize, head[1] as usize);
            if shared > previous.1 || shared + suffix_len > u8::MAX as usize || shared + suffix_len == 0 {
                return Err(LexiconError::Corrupt(at));
            }
            let start = words.len();
            words.extend_from_within(previous.0..previous.0 + shared);
            words.extend_from_slice(take(&mut pos, suffix_len)?);
            let phone_len = take(&mut pos, 1)?[0] as usize;
            let phone_start = phones.len();
            decode(take(&mut pos, phone_len)?, pos, &mut phones)?;
            if ipa {
                collapse_repeats(&mut phones, phone_start);
            }
            let phone_len = u8::try_from(phones.len() - phone_start).map_err(|_| LexiconError::Corrupt(at))?;
            let word_len = shared + suffix_len;
            if entries.last().is_some_and(|e: &Entry| words[e.word as usize..][..e.word_len as usize] >= words[start..]) {
                return Err(LexiconError::Corrupt(at)); // unsorted: binary search would miss words
            }
            entries.push(Entry { word: start as u32, word_len: word_len as u8, phones: phone_start as u32, phone_len });
            previous = (start, word_len);
        }
        let output_count = take(&mut pos, 1)?[0] as usize;
        let mut rule_outputs = Vec::with_capacity(output_count);
        for _ in 0..output_count {
            let n = take(&mut pos, 1)?[0] as usize;
            let at = pos;
            let mut out = Vec::with_capacity(n);
            decode(take(&mut pos, n)?, at, &mut out)?;
            rule_outputs.push(out);
        }
        let level_count = take(&mut pos, 1)?[0] as usize;
        let mut levels = Vec::with_capacity(level_count);
        for _ in 0..level_count {
            let at = pos;
            let widths = take(&mut pos, 2)?;
            let (left, right) = (widths[0] as usize, widths[1] as usize);
            let rules = u32_at(&mut pos)?;
            let width = left + 1 + right;
            if width > 16 || rules > bytes.len() {
                return Err(LexiconError::Corrupt(at));
            }
            let mut keys = Vec::with_capacity(rules * width);
            let mut outputs = Vec::with_capacity(rules);
            for _ in 0..rules {
                keys.extend_from_slice(take(&mut pos, width)?);
                let o = take(&mut pos, 1)?[0];
                if o as usize >= rule_outputs.len() {
                    return Err(LexiconError::Corrupt(pos - 1));
                }
                outputs.push(o);
            }
            if let Some(previous) = levels.last() {
                let previous: &RuleLevel = previous;
                if left < previous.left || right < previous.right {
                    return Err(LexiconError::Corrupt(at)); // levels must nest
                }
            }
            levels.push(RuleLevel { left, right, keys, outputs });
        }
        if pos != bytes.len() || levels.is_empty() || levels[0].left + levels[0].right != 0 {
            return Err(LexiconError::Corrupt(pos));
        }
        words.shrink_to_fit();
        phones.shrink_to_fit();
        Ok(Lexicon { words, phones, entries, rule_outputs, levels, alphabet, ipa })
    }

    /// Words in the dictionary.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the dictionary has no words.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn word(&self, e: &Entry) -> &[u8] {
        &self.words[e.word as usize..e.word as usize + e.word_len as usize]
    }

    /// The dictionary's pronunciation of a lower-case word (letters, `'`, `-`, `.`).
    pub fn lookup(&self, word: &str) -> Option<&[Phone]> {
        let key = word.as_bytes();
        let i = self.entries.binary_search_by(|e| self.word(e).cmp(key)).ok()?;
        let e = &self.entries[i];
        Some(&self.phones[e.phones as usize..e.phones as usize + e.phone_len as usize])
    }

    /// Every dictionary word with its phones, in byte order.
    pub fn words(&self) -> impl Iterator<Item = (&str, &[Phone])> + '_ {
        self.entries.iter().map(|e| {
            let word = std::str::from_utf8(self.word(e)).unwrap_or("");
            (word, &self.phones[e.phones as usize..e.phones as usize + e.phone_len as usize])
        })
    }

    /// The letter-to-sound rules' pronunciation of a word: the letters of the dictionary's
    /// alphabet are read (case ignored; English: a-z, the others their accented letters too),
    /// anything else is skipped. Empty for a word without letters.
    pub fn guess(&self, word: &str) -> Vec<Phone> {
        let letters: Vec<u8> = word
            .chars()
            .flat_map(char::to_lowercase)
            .filter_map(|c| u8::try_from(u32::from(c)).ok())
            .filter(|&b| self.alphabet[b as usize])
            .collect();
        let mut out = Vec::with_capacity(letters.len() + 2);
        let top = &self.levels[self.levels.len() - 1];
        let mut window = [b'#'; 16];
        for i in 0..letters.len() {
            // the widest window, '#' beyond the word's edges
            for (k, slot) in window[..top.width()].iter_mut().enumerate() {
                let j = i as isize + k as isize - top.left as isize;
                *slot = if j >= 0 && (j as usize) < letters.len() { letters[j as usize] } else { b'#' };
            }
            for level in self.levels.iter().rev() {
                let start = top.left - level.left;
                if let Some(o) = level.find(&window[start..start + level.width()]) {
                    out.extend_from_slice(&self.rule_outputs[o as usize]);
                    break;
                }
            }
        }
        if self.ipa {
            collapse_repeats(&mut out, 0);
        }
        out
    }

    /// The dictionary's pronunciation, or the rules' when the word is not in it.
    pub fn pronounce(&self, word: &str) -> (Vec<Phone>, PhoneSource) {
        match self.lookup(word) {
            Some(p) => (p.to_vec(), PhoneSource::Dictionary),
            None => (self.guess(word), PhoneSource::Rules),
        }
    }
}

/// The tool's hold-back rule: words whose FNV-1a hash is 0 modulo 20 never trained the rules.
pub fn held_back(word: &str) -> bool {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for b in word.bytes() {
        h = (h ^ b as u64).wrapping_mul(0x0100_0000_01B3);
    }
    h.is_multiple_of(20)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(phones: &[Phone]) -> String {
        phones.iter().map(|p| p.name()).collect::<Vec<_>>().join(" ")
    }

    #[test]
    fn the_builtin_dictionary_knows_common_words() {
        let lexicon = Lexicon::builtin();
        assert!(lexicon.len() > 120_000, "{}", lexicon.len());
        assert_eq!(names(lexicon.lookup("bobby").unwrap()), "B AA B IY");
        assert_eq!(lexicon.lookup("thanks").unwrap().iter().map(ToString::to_string).collect::<Vec<_>>().join(" "), "TH AE1 NG K S");
        assert_eq!(names(lexicon.lookup("don't").unwrap()), "D OW N T");
        assert!(lexicon.lookup("zorblaxian").is_none());
        assert!(lexicon.lookup("").is_none());
        let sorted = lexicon.words().zip(lexicon.words().skip(1)).all(|(a, b)| a.0 < b.0);
        assert!(sorted);
    }

    #[test]
    fn letter_to_sound_reads_invented_words_plausibly() {
        let lexicon = Lexicon::builtin();
        // invented words with the pronunciation an English reader would give them
        let cases = [
            ("blimper", "B L IH M P ER"),
            ("mabbet", "M AE B AH T"),
            ("floomp", "F L UW M P"),
            ("pemberly", "P EH M B ER L IY"),
            ("zorblax", "Z AO R B L AE K S"),
            ("brampley", "B R AE M P L IY"),
            ("snibbling", "S N IH B L IH NG"),
            ("bopsy", "B AA P S IY"),
        ];
        let mut total = 0;
        for (word, expected) in cases {
            assert!(lexicon.lookup(word).is_none(), "{word} is in the dictionary; pick another invented word");
            let guess = lexicon.guess(word);
            let truth: Vec<Phone> = expected.split(' ').filter_map(Phone::parse).collect();
            let distance = edit_distance(&guess, &truth);
            println!("{word}: {} (expected {expected}, {distance} edits)", names(&guess));
            // the lips' closures, which lip-sync needs most, are all there
            let bilabials = |p: &[Phone]| p.iter().filter(|p| matches!(p.name(), "P" | "B" | "M")).count();
            assert_eq!(bilabials(&guess), bilabials(&truth), "{word}: {}", names(&guess));
            assert!(distance <= 2, "{word}: {} vs {expected}", names(&guess));
            total += distance;
        }
        assert!(total <= 6, "{total} edits over {} invented words", cases.len());
        assert!(lexicon.guess("").is_empty());
        assert!(lexicon.guess("1234").is_empty());
    }

    #[test]
    fn letter_to_sound_on_held_back_dictionary_words() {
        let lexicon = Lexicon::builtin();
        let (mut words, mut right, mut errors, mut phones) = (0usize, 0usize, 0usize, 0usize);
        for (word, truth) in lexicon.words() {
            if !held_back(word) || word.contains('.') || !word.bytes().any(|b| b.is_ascii_alphabetic()) {
                continue;
            }
            let truth: Vec<Phone> = truth.iter().map(|p| p.unstressed()).collect();
            let guess = lexicon.guess(word);
            words += 1;
            right += (guess == truth) as usize;
            errors += edit_distance(&guess, &truth);
            phones += truth.len();
        }
        let word_accuracy = right as f64 / words as f64;
        let phone_error = errors as f64 / phones as f64;
        println!("letter-to-sound on {words} held-back words: word accuracy {word_accuracy:.3}, phone error rate {phone_error:.3}");
        assert!(words > 5000);
        assert!(word_accuracy > 0.45 && phone_error < 0.15, "{word_accuracy} {phone_error}");
    }

    /// Issue 19: every other language's dictionary loads, reads its common words as the source
    /// lexicon does, and its letter-to-sound rules are measured on the held-back words (the
    /// asset keeps them; the rules never saw them). The floors sit a little under what was
    /// measured when the assets were built (`tools/build_lexicon_gruut.py` reports the same
    /// numbers over IPA).
    #[test]
    fn each_language_reads_its_words_and_guesses_held_back_ones() {
        let cases = [
            (Language::French, "bonjour", "B AO ZH UW R", 0.70),
            (Language::French, "lune", "L UW N", 0.70),
            (Language::Spanish, "lobo", "L OW B OW", 0.80),
            (Language::Spanish, "perro", "P EY R OW", 0.80),
            (Language::German, "zeit", "T S AA EY T", 0.60),
            (Language::German, "schön", "SH UH N", 0.60),
            (Language::Italian, "pizza", "P IY T S AA", 0.60),
            (Language::Italian, "figlio", "F IY L OW", 0.60),
            (Language::Portuguese, "mãe", "M AH Y", 0.55),
            (Language::Portuguese, "bom", "B OW", 0.55),
        ];
        for (language, word, expected, floor) in cases {
            let lexicon = Lexicon::of(language);
            let (phones, _) = lexicon.pronounce(word);
            assert_eq!(names(&phones), expected, "{language:?} {word}");
            let (mut words, mut right, mut errors, mut total) = (0usize, 0usize, 0usize, 0usize);
            for (word, truth) in lexicon.words() {
                if !held_back(word) {
                    continue;
                }
                let guess = lexicon.guess(word);
                words += 1;
                right += (guess == truth) as usize;
                errors += edit_distance(&guess, truth);
                total += truth.len();
            }
            let (accuracy, phone_error) = (right as f64 / words as f64, errors as f64 / total as f64);
            println!("{language:?}: {} words kept; letter-to-sound on {words} held-back words: word accuracy {accuracy:.3}, mouth-phone error rate {phone_error:.3}", lexicon.len());
            assert!(words > 1000, "{language:?}: {words} held-back words");
            assert!(accuracy > floor && phone_error < 0.08, "{language:?}: {accuracy} {phone_error}");
        }
    }

    #[test]
    fn ipa_dictionary_files_are_checked() {
        let bytes = BUILTIN_FR;
        for cut in [12, 40, bytes.len() / 2, bytes.len() - 1] {
            assert!(Lexicon::from_bytes(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        // a phone the inventory lacks is named
        let mut bad = bytes.to_vec();
        let alphabet = bad[8] as usize;
        let first_phone = 8 + 1 + alphabet + 1;
        assert_eq!(bad[first_phone], 1, "the first phone is one byte long");
        bad[first_phone + 1] = b'Q';
        assert!(matches!(Lexicon::from_bytes(&bad), Err(LexiconError::UnknownPhone(p)) if p == "Q"));
    }

    fn edit_distance(a: &[Phone], b: &[Phone]) -> usize {
        let mut prev: Vec<usize> = (0..=b.len()).collect();
        for (i, x) in a.iter().enumerate() {
            let mut cur = vec![i + 1];
            for (j, y) in b.iter().enumerate() {
                cur.push((prev[j + 1] + 1).min(cur[j] + 1).min(prev[j] + (x != y) as usize));
            }
            prev = cur;
        }
        prev[b.len()]
    }

    #[test]
    fn phones_parse_and_print() {
        assert_eq!(Phone::parse("ah0").unwrap().to_string(), "AH0");
        assert_eq!(Phone::parse("ZH").unwrap().name(), "ZH");
        assert_eq!(Phone::parse("ZH").unwrap().stress(), None);
        assert!(Phone::parse("Q").is_none() && Phone::parse("AH7").is_none() && Phone::parse("").is_none());
        assert!(Phone::from_code(200).is_none());
    }

    #[test]
    fn bad_dictionary_files_are_typed_errors() {
        assert!(matches!(Lexicon::from_bytes(b"nonsense bytes"), Err(LexiconError::BadMagic)));
        let bytes = BUILTIN;
        for cut in [12, 1000, bytes.len() / 2, bytes.len() - 1] {
            assert!(matches!(Lexicon::from_bytes(&bytes[..cut]), Err(LexiconError::Corrupt(_))), "cut at {cut}");
        }
        let mut bad = bytes.to_vec();
        bad[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(Lexicon::from_bytes(&bad).is_err());
    }
}
