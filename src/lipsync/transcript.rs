//! A line's script as words with phones: [`Transcript::parse`] turns the text a game's script
//! holds into [`ScriptWord`]s for [`super::align`].
//!
//! What the text may hold:
//! - Words in any case; curly apostrophes count as `'`; accented Latin letters are read without
//!   their accents (`café` as `cafe`). Contractions and possessives (`don't`, `Gregson's`) come
//!   from the dictionary, or stem + `S` / `Z` / `IH Z`.
//! - Hyphenated words (`well-known`) are read whole when the dictionary has them, else part by
//!   part; all-capital words the dictionary lacks (`NPC`) are spelt letter by letter.
//! - Numbers: `42`, `1,000,000`, `3.5`, `-7`, ordinals `1st` `22nd`, years `1999` `2024`, `$5`,
//!   `50%`.
//! - Punctuation: `. ! ? ; : -- ...` and dashes mark a likely pause; `,` a weaker one. Other
//!   symbols are ignored.
//! - Disfluencies `um uh uhm umm er erm hmm mm ah eh`: aligned when they are heard and skipped
//!   when they are not.
//! - Non-speech in brackets, `[laughs]`, `<cough>`, `(sighs)`, `*gasps*`: a stretch of any sound
//!   whose mouth comes from the no-transcript analysis. A lone `*` (a telephone key) is a symbol.
//! - An invented name's pronunciation, in braces right after the word or alone:
//!   `Zorblax{Z AO1 R B L AE2 K S}` or `{Z AO R B L AE K S}`: CMUdict (ARPAbet) phones separated
//!   by spaces, stress digits optional.
//! - Words in another script (Cyrillic, CJK, ...) cannot be pronounced here: each becomes an
//!   [`WordKind::Unpronounceable`] stretch whose mouth comes from the no-transcript analysis.
//!
//! In French, Spanish, German, Italian and Portuguese ([`Transcript::parse_in`]) words keep their
//! accents and are read with that language's lexicon and letter-to-sound rules; elided words
//! (`l'homme`, `qu'il`, `dell'arte`) are split at the apostrophe; numbers use the language's
//! words, `,` as the decimal mark and `.` between groups of three digits; each language's
//! filled pauses (`euh`, `äh`, `ehm`, ...) are disfluencies; an inline pronunciation may be IPA
//! (`Nguyen{ŋ u j ɛ n}`). Letters outside Latin-1 (Cyrillic, Greek, CJK) are unpronounceable, as
//! in English. Two rules run over the words after the lexicon: Spanish /b d/ between sounds are
//! approximants, and Portuguese vowels follow the spelling's stress (the stressed /a/ open, and
//! in Brazilian `pt-BR` the /a/ before it; European `pt` also reduces unstressed /o/ and final
//! `-e`, keeps /t d/ plain before [i], where Brazilian `pt-BR` palatalises them as the lexicon
//! does; both end a nasal vowel closed by a spelled `m` or `n` in a nasal consonant).
//!
//! Errors ([`TranscriptError`]): an empty text, a text with nothing to say (only punctuation or
//! whitespace), more than [`MAX_WORDS`] words, a bad inline pronunciation, an unclosed bracket.

use super::language::Language;
use super::lexicon::{Lexicon, PhoneSource};
use super::phones::{Phone, is_vowel};
use super::{ipa, spelling};

/// Longest script accepted, in words (about 6 hours of speech): a line, a scene or a chapter,
/// never a whole book at once.
pub const MAX_WORDS: usize = 50_000;

/// What kind of thing a script word is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WordKind {
    /// A word with phones (from the dictionary, the rules or given inline).
    Spoken(PhoneSource),
    /// `um`, `uh` and the like: aligned when heard, skipped when not.
    Disfluency,
    /// Bracketed non-speech (`[laughs]`): any sound, mouth from the no-transcript analysis.
    NonSpeech,
    /// A word with no Latin letters: spoken but not pronounceable here.
    Unpronounceable,
}

/// How likely a pause is after a word, from the punctuation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum PauseHint {
    /// No punctuation.
    None,
    /// A comma.
    Weak,
    /// End of a sentence or clause (`. ! ? ; :`, dashes, ellipsis).
    Strong,
}

/// One word of a script.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptWord {
    /// The word as it will be aligned (lower case, numbers spelt out; the bracket's text for
    /// non-speech).
    pub text: String,
    /// Its phones (empty for non-speech and unpronounceable words).
    pub phones: Vec<Phone>,
    /// What it is.
    pub kind: WordKind,
    /// Pause likelihood after it.
    pub pause_after: PauseHint,
    /// Byte range of the word in the original text.
    pub source: std::ops::Range<usize>,
}

/// A parsed script.
#[derive(Clone, Debug, PartialEq)]
pub struct Transcript {
    /// The words in order.
    pub words: Vec<ScriptWord>,
    /// The language it was read in (the alignment allows lower fits outside English, see
    /// [`super::AlignParams::language_allowance`]).
    pub language: Language,
}

/// A script that cannot be used.
#[derive(Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TranscriptError {
    /// Nothing but whitespace.
    #[error("the transcript is empty; pass the line's text, or analyse without a transcript")]
    Empty,
    /// Only punctuation or symbols.
    #[error("the transcript has no words, only punctuation or symbols; pass the words spoken")]
    NoWords,
    /// Too many words.
    #[error("the transcript has {words} words, at most {max} can be aligned at once; split the recording and its text")]
    TooLong {
        /// Words found (counting stopped a little past the limit).
        words: usize,
        /// `MAX_WORDS`.
        max: usize,
    },
    /// A `{...}` pronunciation with a phone that is neither ARPAbet nor in the IPA inventory.
    #[error("inline pronunciation {{{text}}} at byte {at}: {phone:?} is neither an ARPAbet phone (e.g. `{{Z AO1 R B L AE2 K S}}`) nor an IPA phone of assets/lipsync/ipa_phones.tsv (e.g. `{{z ɔ ʁ b l a k s}}`)")]
    BadPronunciation {
        /// The braces' contents.
        text: String,
        /// The offending phone.
        phone: String,
        /// Byte offset of the opening brace.
        at: usize,
    },
    /// A bracket or brace opened and never closed (a lone `*` is read as a symbol).
    #[error("{open:?} at byte {at} is never closed; close it, or remove it")]
    Unclosed {
        /// The opening character.
        open: char,
        /// Its byte offset.
        at: usize,
    },
}

const DISFLUENCIES: [&str; 12] = ["um", "umm", "uh", "uhh", "uhm", "er", "erm", "hmm", "mm", "mmm", "ah", "eh"];

impl Transcript {
    /// Parses a script with the built-in dictionary (see the module doc for what it may hold).
    pub fn parse(text: &str) -> Result<Transcript, TranscriptError> {
        Transcript::parse_with(Lexicon::builtin(), text)
    }

    /// Parses a script in `language` with its built-in dictionary and spelling rules.
    pub fn parse_in(text: &str, language: Language) -> Result<Transcript, TranscriptError> {
        Transcript::parse_text(Lexicon::of(language), language, text)
    }

    /// Parses an English script with `lexicon`.
    pub fn parse_with(lexicon: &Lexicon, text: &str) -> Result<Transcript, TranscriptError> {
        Transcript::parse_text(lexicon, Language::English, text)
    }

    fn parse_text(lexicon: &Lexicon, language: Language, text: &str) -> Result<Transcript, TranscriptError> {
        if text.trim().is_empty() {
            return Err(TranscriptError::Empty);
        }
        let mut words: Vec<ScriptWord> = Vec::new();
        let mut chars = text.char_indices().peekable();
        let mut token = String::new();
        let mut token_start = 0;
        let flush = |token: &mut String, start: usize, end: usize, words: &mut Vec<ScriptWord>| {
            if !token.is_empty() {
                match language {
                    Language::English => push_token(lexicon, token, start..end, words),
                    _ => push_token_in(lexicon, language, token, start..end, words),
                }
                token.clear();
            }
        };
        while let Some((at, c)) = chars.next() {
            if words.len() > MAX_WORDS {
                return Err(TranscriptError::TooLong { words: words.len(), max: MAX_WORDS });
            }
            let closing = match c {
                '[' => Some(']'),
                '<' => Some('>'),
                '(' => Some(')'),
                '*' => Some('*'),
                _ => None,
            };
            if let Some(close) = closing {
                flush(&mut token, token_start, at, &mut words);
                let body_start = at + c.len_utf8();
                let end = match text[body_start..].find(close) {
                    Some(end) => end + body_start,
                    // a lone `*` is a symbol ("press * to go back"), not a stage direction
                    None if c == '*' => continue,
                    None => return Err(TranscriptError::Unclosed { open: c, at }),
                };
                let label = text[body_start..end].trim().to_lowercase();
                while chars.peek().is_some_and(|&(i, _)| i <= end) {
                    chars.next();
                }
                if label.is_empty() {
                    continue; // "()" or "[ ]": nothing happens there
                }
                words.push(ScriptWord {
                    text: label,
                    phones: Vec::new(),
                    kind: WordKind::NonSpeech,
                    pause_after: PauseHint::None,
                    source: at..end + 1,
                });
                continue;
            }
            if c == '{' {
                let end = text[at..].find('}').ok_or(TranscriptError::Unclosed { open: '{', at })? + at;
                let body = &text[at + 1..end];
                let arpabet: Option<Vec<Phone>> = body.split_whitespace().map(Phone::parse).collect();
                // ARPAbet is ASCII with at least one phone of it; anything else is read as IPA
                let looks_arpabet = body.is_ascii() && body.split_whitespace().any(|p| Phone::parse(p).is_some());
                let phones = match arpabet {
                    Some(phones) => phones,
                    None if looks_arpabet => {
                        let phone = body.split_whitespace().find(|p| Phone::parse(p).is_none()).unwrap_or_default();
                        return Err(TranscriptError::BadPronunciation { text: body.into(), phone: phone.into(), at });
                    }
                    None => ipa::parse(body)
                        .map(|p| p.iter().flat_map(|p| p.mouth.iter().copied()).collect())
                        .map_err(|phone| TranscriptError::BadPronunciation { text: body.into(), phone, at })?,
                };
                let name = if token.is_empty() { body.trim().to_lowercase() } else { std::mem::take(&mut token).to_lowercase() };
                let start = if name.is_empty() || token_start > at { at } else { token_start };
                if !phones.is_empty() {
                    words.push(ScriptWord {
                        text: name,
                        phones,
                        kind: WordKind::Spoken(PhoneSource::Given),
                        pause_after: PauseHint::None,
                        source: start.min(at)..end + 1,
                    });
                }
                token.clear();
                while chars.peek().is_some_and(|&(i, _)| i <= end) {
                    chars.next();
                }
                continue;
            }
            let joins_word = c.is_alphanumeric()
                || ((c == '\'' || c == '\u{2019}' || c == '-' || c == '.' || c == ',' || c == '%')
                    && !token.is_empty()
                    && chars.peek().is_some_and(|&(_, n)| n.is_alphanumeric()))
                || (c == '%' && token.chars().last().is_some_and(|l| l.is_ascii_digit()))
                || ((c == '$' || c == '-') && token.is_empty() && chars.peek().is_some_and(|&(_, n)| n.is_ascii_digit()));
            // a comma or period joins only digits (1,000 and 3.5), never words
            let joins_word = joins_word
                && (!(c == ',' || c == '.') || token.chars().last().is_some_and(|l| l.is_ascii_digit()) || is_abbreviation(&token, c));
            if joins_word {
                if token.is_empty() {
                    token_start = at;
                }
                token.push(if c == '\u{2019}' { '\'' } else { c });
                continue;
            }
            flush(&mut token, token_start, at, &mut words);
            let hint = match c {
                '.' | '!' | '?' | ';' | ':' | '\u{2014}' | '\u{2013}' | '\u{2026}' => PauseHint::Strong,
                '-' if chars.peek().is_some_and(|&(_, n)| n == '-' || n.is_whitespace()) => PauseHint::Strong,
                ',' => PauseHint::Weak,
                _ => PauseHint::None,
            };
            if let Some(last) = words.last_mut() {
                last.pause_after = last.pause_after.max(hint);
            }
        }
        flush(&mut token, token_start, text.len(), &mut words);
        if words.len() > MAX_WORDS {
            return Err(TranscriptError::TooLong { words: words.len(), max: MAX_WORDS });
        }
        if words.is_empty() {
            return Err(TranscriptError::NoWords);
        }
        if language == Language::Spanish {
            spanish_approximants(&mut words);
        }
        if matches!(language, Language::Portuguese | Language::BrazilianPortuguese) {
            portuguese_from_spelling(&mut words, language == Language::Portuguese);
        }
        Ok(Transcript { words, language })
    }

    /// Phones to align, over all spoken words.
    pub fn phone_count(&self) -> usize {
        self.words.iter().map(|w| w.phones.len()).sum()
    }
}

/// `U.S.` style letters with dots: a period right after a single letter joins the token.
fn is_abbreviation(token: &str, c: char) -> bool {
    c == '.' && token.rsplit('.').next().is_some_and(|last| last.chars().count() == 1 && last.chars().all(char::is_alphabetic))
}

/// Folds an accented Latin letter to ASCII (`é` -> `e`, `ß` -> `ss`); `None` for other letters.
fn fold(c: char) -> Option<&'static str> {
    Some(match c.to_lowercase().next().unwrap_or(c) {
        'à' | 'á' | 'â' | 'ã' | 'ä' | 'å' | 'ā' => "a",
        'ç' | 'č' | 'ć' => "c",
        'è' | 'é' | 'ê' | 'ë' | 'ē' | 'ę' => "e",
        'ì' | 'í' | 'î' | 'ï' | 'ī' => "i",
        'ñ' | 'ń' => "n",
        'ò' | 'ó' | 'ô' | 'õ' | 'ö' | 'ø' | 'ō' => "o",
        'ù' | 'ú' | 'û' | 'ü' | 'ū' => "u",
        'ý' | 'ÿ' => "y",
        'š' | 'ś' => "s",
        'ž' | 'ź' | 'ż' => "z",
        'ł' => "l",
        'æ' => "ae",
        'œ' => "oe",
        'ß' => "ss",
        _ => return None,
    })
}

fn push_token(lexicon: &Lexicon, token: &str, source: std::ops::Range<usize>, words: &mut Vec<ScriptWord>) {
    let spoken = |text: String, phones: Vec<Phone>, how: PhoneSource| ScriptWord {
        text,
        phones,
        kind: WordKind::Spoken(how),
        pause_after: PauseHint::None,
        source: source.clone(),
    };
    // numbers first: they carry their own punctuation
    if token.starts_with(|c: char| c.is_ascii_digit() || c == '$' || c == '-') && token.chars().any(|c| c.is_ascii_digit()) {
        for word in spelling::numeral(Language::English, token) {
            let (phones, how) = pronounce_word(lexicon, &word);
            words.push(spoken(word, phones, how));
        }
        return;
    }
    let mut ascii = String::with_capacity(token.len());
    let mut foreign = false;
    for c in token.chars() {
        if c.is_ascii() {
            ascii.push(c.to_ascii_lowercase());
        } else if let Some(f) = fold(c) {
            ascii.push_str(f);
        } else if c.is_alphabetic() || c.is_numeric() {
            foreign = true;
        }
    }
    if foreign || !ascii.bytes().any(|b| b.is_ascii_alphanumeric()) {
        words.push(ScriptWord {
            text: token.to_lowercase(),
            phones: Vec::new(),
            kind: if foreign { WordKind::Unpronounceable } else { WordKind::NonSpeech },
            pause_after: PauseHint::None,
            source,
        });
        return;
    }
    if DISFLUENCIES.contains(&ascii.as_str()) {
        let phones = lexicon.lookup(&ascii).map(<[Phone]>::to_vec).unwrap_or_else(|| disfluency_phones(&ascii));
        words.push(ScriptWord { text: ascii, phones, kind: WordKind::Disfluency, pause_after: PauseHint::None, source });
        return;
    }
    let all_caps = token.chars().filter(|c| c.is_alphabetic()).count() >= 2 && token.chars().all(|c| !c.is_lowercase());
    if lexicon.lookup(&ascii).is_none() {
        if all_caps && ascii.len() <= 6 && ascii.bytes().all(|b| b.is_ascii_alphabetic()) {
            let mut phones = Vec::new();
            for letter in ascii.chars() {
                phones.extend(lexicon.lookup(&letter.to_string()).map(<[Phone]>::to_vec).unwrap_or_default());
            }
            words.push(spoken(ascii, phones, PhoneSource::Dictionary));
            return;
        }
        if ascii.contains('-') {
            for part in ascii.split('-').filter(|p| !p.is_empty()) {
                let (phones, how) = pronounce_word(lexicon, part);
                words.push(spoken(part.to_string(), phones, how));
            }
            return;
        }
    }
    let (phones, how) = pronounce_word(lexicon, &ascii);
    words.push(spoken(ascii, phones, how));
}

/// Phones of a lower-case ASCII word: the dictionary, a possessive or plural of a dictionary
/// word, or the letter-to-sound rules.
fn pronounce_word(lexicon: &Lexicon, word: &str) -> (Vec<Phone>, PhoneSource) {
    if let Some(p) = lexicon.lookup(word) {
        return (p.to_vec(), PhoneSource::Dictionary);
    }
    let stem = word.strip_suffix("'s").or_else(|| word.strip_suffix("s'"));
    if let Some(stem) = stem
        && let Some(p) = lexicon.lookup(stem)
    {
        let mut phones = p.to_vec();
        let last = phones.last().map(|p| p.name()).unwrap_or("");
        let suffix: &[&str] = match last {
            "S" | "Z" | "SH" | "ZH" | "CH" | "JH" => &["IH0", "Z"],
            "P" | "T" | "K" | "F" | "TH" => &["S"],
            _ => &["Z"],
        };
        phones.extend(suffix.iter().filter_map(|s| Phone::parse(s)));
        return (phones, PhoneSource::Dictionary);
    }
    if word.contains('.') {
        // abbreviations: the dictionary spells them with a final dot (u.s.), else letter by letter
        if let Some(p) = lexicon.lookup(&format!("{word}.")) {
            return (p.to_vec(), PhoneSource::Dictionary);
        }
        let letters: Option<Vec<Phone>> =
            word.split('.').filter(|l| !l.is_empty()).map(|l| lexicon.lookup(l).map(<[Phone]>::to_vec)).collect::<Option<Vec<_>>>().map(|v| v.concat());
        if let Some(phones) = letters {
            return (phones, PhoneSource::Dictionary);
        }
    }
    let plain: String = word.chars().filter(|c| c.is_ascii_alphanumeric()).collect();
    if plain != word
        && let Some(p) = lexicon.lookup(&plain)
    {
        return (p.to_vec(), PhoneSource::Dictionary);
    }
    (lexicon.guess(word), PhoneSource::Rules)
}

/// The mouth phones of an IPA text from the spelling tables (which a unit test checks).
fn ipa_phones(text: &str) -> Vec<Phone> {
    ipa::parse(text).map(|p| p.iter().flat_map(|p| p.mouth.iter().copied()).collect()).unwrap_or_default()
}

/// A word of a script in a language other than English (see the module doc).
fn push_token_in(lexicon: &Lexicon, language: Language, token: &str, source: std::ops::Range<usize>, words: &mut Vec<ScriptWord>) {
    let word_of = |text: String, phones: Vec<Phone>, kind: WordKind| ScriptWord { text, phones, kind, pause_after: PauseHint::None, source: source.clone() };
    if token.starts_with(|c: char| c.is_ascii_digit() || c == '-') && token.chars().any(|c| c.is_ascii_digit()) {
        for word in spelling::numeral(language, token) {
            let (phones, how) = pronounce_in(lexicon, &word);
            words.push(word_of(word, phones, WordKind::Spoken(how)));
        }
        return;
    }
    let word: String = token.chars().flat_map(char::to_lowercase).collect::<String>().replace('œ', "oe").replace('æ', "ae");
    let foreign = word.chars().any(|c| (c.is_alphabetic() && u32::from(c) > 0xFF) || (c.is_numeric() && !c.is_ascii_digit()));
    if foreign || !word.chars().any(char::is_alphanumeric) {
        let kind = if foreign { WordKind::Unpronounceable } else { WordKind::NonSpeech };
        words.push(word_of(word, Vec::new(), kind));
        return;
    }
    if let Some(ipa) = spelling::filler(language, &word) {
        words.push(word_of(word, ipa_phones(ipa), WordKind::Disfluency));
        return;
    }
    if let Some(p) = lexicon.lookup(&word) {
        words.push(word_of(word.clone(), p.to_vec(), WordKind::Spoken(PhoneSource::Dictionary)));
        return;
    }
    // an elided word before an apostrophe (l'homme, qu'il, dell'arte, un po')
    if let Some((head, tail)) = word.split_once('\'') {
        if let Some(ipa) = spelling::enclitic(language, tail) {
            push_token_in(lexicon, language, head, source.clone(), words);
            words.push(word_of(format!("'{tail}"), ipa_phones(ipa), WordKind::Spoken(PhoneSource::Dictionary)));
            return;
        }
        match spelling::elision(language, head) {
            Some(ipa) => words.push(word_of(format!("{head}'"), ipa_phones(ipa), WordKind::Spoken(PhoneSource::Dictionary))),
            None if !head.is_empty() => {
                let (phones, how) = pronounce_in(lexicon, head);
                words.push(word_of(head.to_string(), phones, WordKind::Spoken(how)));
            }
            None => {}
        }
        if !tail.is_empty() {
            push_token_in(lexicon, language, tail, source.clone(), words);
        }
        return;
    }
    if word.contains('-') {
        for part in word.split('-').filter(|p| !p.is_empty()) {
            push_token_in(lexicon, language, part, source.clone(), words);
        }
        return;
    }
    let (phones, how) = pronounce_in(lexicon, &word);
    words.push(word_of(word, phones, WordKind::Spoken(how)));
}

/// Spanish /b d/ are approximants [β ð] except after a pause, a nasal (and /d/ after /l/): the
/// lips come near for [β] but do not close. The lexicon is phonemic (`lobo` l o b o), so the rule
/// runs over the script's words, across word boundaries where no punctuation marks a pause.
fn spanish_approximants(words: &mut [ScriptWord]) {
    let [b, d, v, dh] = ["B", "D", "V", "DH"].map(|p| Phone::parse(p).expect("ARPAbet"));
    let mut previous: Option<Phone> = None;
    for word in words.iter_mut() {
        if !matches!(word.kind, WordKind::Spoken(_)) {
            previous = None;
            continue;
        }
        for phone in word.phones.iter_mut() {
            // after a pause or a nasal the stop stays (and /d/ after /l/)
            let after = previous.map(|p| p.name()).filter(|a| !matches!(*a, "M" | "N" | "NG"));
            if *phone == b && after.is_some() {
                *phone = v;
            } else if *phone == d && after.is_some_and(|a| a != "L") {
                *phone = dh;
            }
            previous = Some(*phone);
        }
        if word.pause_after != PauseHint::None {
            previous = None;
        }
    }
}

/// Portuguese vowels and nasal codas from the spelling. The lexicon (gruut's) is Brazilian and
/// writes every /a/ as [ɐ], whose mouth (AH) is half open; stressed /a/ is open [a] (`casa`
/// [ˈkazɐ], `está`, `almoçar`), so the stressed one becomes AA, in both, and in Brazilian `pt-BR`
/// an /a/ before the stress too (`casado` [kaˈzadu]). European Portuguese (`pt`) also closes
/// unstressed /o/ before the stress to [u] (`bonito` [buˈnitu]) and a final `-e` to [ɨ] (`tarde`
/// [ˈtaɾdɨ], IH), and never palatalises /t d/ before [i] (`gente` [ˈʒẽtɨ], not [ˈʒẽtʃi]). Stress
/// follows the spelling: an acute, grave, circumflex or tilde accent marks it (the last two a nasal
/// or closed vowel, which keeps AH); else words ending in a vowel, `-s` after one, `-am`, `-em` or
/// `-ens` stress their next-to-last vowel and the others their last. An /a/ before a nasal
/// consonant stays AH (`cama` [ˈkɐmɐ], `branco`), and an unaccented word of one vowel ending in one
/// (`a`, `da`, `mas`: clitics) and `para`, `pela`, `pelo` are left unstressed. In both, a vowel
/// made nasal by an `m` or `n` that closes its syllable (`campo`, `branco`, `bom`, not `cama` or
/// `manhã`) also ends in the nasal consonant the lexicon's nasal vowel leaves out, as the lips and
/// tongue close for the next sound: M before P or B (`comprou` K UW M P ...), N before a coronal,
/// NG before anything else and at the word's end (after a nasal diphthong's glide: `também` T AH M
/// B EY Y NG). Without it the alignment has no phone for the murmur's frames, and gives them to a
/// pause or to the next consonant's closure.
fn portuguese_from_spelling(words: &mut [ScriptWord], european: bool) {
    /// Words of two vowels said unstressed before the next word.
    const UNSTRESSED_PT: [&str; 4] = ["para", "pela", "pelas", "pelo"];
    let is_vowel_letter = |c: char| "aeiouáàâãéêíóôõúü".contains(c);
    let [ah, aa, ow, uw, iy, ih, m, n, ng] = ["AH", "AA", "OW", "UW", "IY", "IH", "M", "N", "NG"].map(|p| Phone::parse(p).expect("ARPAbet"));
    for word in words.iter_mut() {
        if !matches!(word.kind, WordKind::Spoken(_)) {
            continue;
        }
        let letters: Vec<char> = word.text.chars().filter(|c| c.is_alphabetic()).collect();
        if european {
            // /t d/ stay plain before [i]: the lexicon's t ʃ and d ʒ there are Brazilian
            let mut i = 0;
            while i + 2 < word.phones.len() {
                let pair = (word.phones[i].name(), word.phones[i + 1].name());
                if word.phones[i + 2] == iy && matches!(pair, ("T", "SH") | ("D", "ZH")) {
                    word.phones.remove(i + 1);
                }
                i += 1;
            }
        }
        let nuclei: Vec<usize> = (0..word.phones.len()).filter(|&i| is_vowel(word.phones[i].name())).collect();
        // vowel-letter groups as (first, end) letter indices; u after q or g is a glide
        let mut groups: Vec<(usize, usize)> = Vec::new();
        for (k, &c) in letters.iter().enumerate() {
            let vowel = is_vowel_letter(c) && !(c == 'u' && k > 0 && matches!(letters[k - 1], 'q' | 'g'));
            match groups.last_mut() {
                Some(g) if vowel && g.1 == k => g.1 = k + 1,
                _ if vowel => groups.push((k, k + 1)),
                _ => {}
            }
        }
        // the spelling's syllables must be the phones' (not so in a hiatus, `dia`, or a lexicon
        // slip, `aqui` ɐ k j): then the stressed group is the stressed phone
        if groups.len() != nuclei.len() || UNSTRESSED_PT.contains(&word.text.as_str()) {
            continue;
        }
        let group_of = |marks: &str| groups.iter().position(|&(a, b)| letters[a..b].iter().any(|&c| marks.contains(c)));
        let text: String = letters.iter().collect();
        let stem = text.strip_suffix('s').unwrap_or(&text);
        let penultimate = stem.ends_with(['a', 'e', 'o']) || ["am", "em", "ens"].iter().any(|e| text.ends_with(e));
        let stressed = group_of("áàéíóú")
            .or_else(|| group_of("âêôãõ"))
            .or_else(|| groups.len().checked_sub(if penultimate { 2 } else { 1 }));
        let Some(k) = stressed else { continue };
        let (first, end) = groups[k];
        // whether the vowel group ending at letter `end` is followed by an m or n
        let before_nasal = |end: usize| matches!(letters.get(end), Some('m' | 'n'));
        // a circumflex or tilde, or an m or n after it, makes the vowel nasal or closed
        let nasal = letters[first..end].iter().any(|&c| "âêôãõ".contains(c)) || before_nasal(end);
        let at = nuclei[k];
        if word.phones[at] == ah && !nasal {
            word.phones[at] = aa;
        }
        if european {
            // unstressed /o/ is [u], but not as the word's first sound (`obrigado` [ɔbɾiˈɣadu])
            for (j, &at) in nuclei.iter().enumerate() {
                if j != k && at != 0 && word.phones[at] == ow {
                    word.phones[at] = uw;
                }
            }
            let final_e = letters.last() == Some(&'e') || letters.ends_with(&['e', 's']);
            if final_e && k + 1 < nuclei.len() && word.phones[nuclei[nuclei.len() - 1]] == iy {
                word.phones[nuclei[nuclei.len() - 1]] = ih;
            }
        } else {
            // Brazilian /a/ before the stress is open too (`casado` [kaˈzadu]; European [kɐˈzadu])
            for (&(first, end), &at) in groups.iter().zip(&nuclei).take(k) {
                if letters[first] == 'a' && word.phones[at] == ah && !before_nasal(end) {
                    word.phones[at] = aa;
                }
            }
        }
        // a vowel nasal by an m or n closing its syllable ends in a nasal murmur, which the
        // lexicon's nasal vowel omits: M before a bilabial, N before a coronal, else NG
        for (&(_, end), &at) in groups.iter().zip(&nuclei).rev() {
            let coda = before_nasal(end) && letters.get(end + 1).is_none_or(|&c| !is_vowel_letter(c) && c != 'h');
            if !coda {
                continue;
            }
            let mut after = at + 1;
            // a nasal diphthong's glide comes first (`bem` [bẽj̃], `também`)
            if word.phones.get(after).is_some_and(|p| matches!(p.name(), "Y" | "W")) {
                after += 1;
            }
            let next = word.phones.get(after).map(|p| p.name());
            if matches!(next, Some("M" | "N" | "NG")) {
                continue;
            }
            let murmur = match next {
                Some("P" | "B") => m,
                Some("T" | "D" | "DX" | "S" | "Z" | "L" | "R" | "SH" | "ZH" | "CH" | "JH") => n,
                _ => ng,
            };
            word.phones.insert(after, murmur);
        }
    }
}

/// A lower-case word's phones from the dictionary, else from the rules.
fn pronounce_in(lexicon: &Lexicon, word: &str) -> (Vec<Phone>, PhoneSource) {
    match lexicon.lookup(word) {
        Some(p) => (p.to_vec(), PhoneSource::Dictionary),
        None => (lexicon.guess(word), PhoneSource::Rules),
    }
}

fn disfluency_phones(word: &str) -> Vec<Phone> {
    let text = match word {
        "umm" | "uhm" => "AH1 M",
        "uhh" => "AH1",
        "er" | "erm" => "ER1 M",
        "mm" | "mmm" => "M",
        "eh" => "EH1",
        _ => "AH1",
    };
    text.split(' ').filter_map(Phone::parse).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(t: &Transcript) -> Vec<&str> {
        t.words.iter().map(|w| w.text.as_str()).collect()
    }

    fn phones(t: &Transcript) -> String {
        t.words.iter().flat_map(|w| w.phones.iter().map(|p| p.name())).collect::<Vec<_>>().join(" ")
    }

    #[test]
    fn words_case_punctuation_and_contractions() {
        let t = Transcript::parse("He turned sharply, and faced Gregson's DOG. Don't!").unwrap();
        assert_eq!(texts(&t), ["he", "turned", "sharply", "and", "faced", "gregson's", "dog", "don't"]);
        assert_eq!(t.words[2].pause_after, PauseHint::Weak);
        assert_eq!(t.words[6].pause_after, PauseHint::Strong);
        assert_eq!(t.words[0].pause_after, PauseHint::None);
        assert_eq!(t.words[5].phones.iter().map(|p| p.name()).collect::<Vec<_>>(), ["G", "R", "EH", "G", "S", "AH", "N", "Z"]);
        assert!(t.words.iter().all(|w| w.kind == WordKind::Spoken(PhoneSource::Dictionary)));
        let curly = Transcript::parse("don\u{2019}t").unwrap();
        assert_eq!(texts(&curly), ["don't"]);
        assert_eq!(&"He turned sharply"[t.words[1].source.clone()], "turned");
    }

    #[test]
    fn numbers_are_spelt_out() {
        let say = |s: &str| texts(&Transcript::parse(s).unwrap()).join(" ");
        assert_eq!(say("42"), "forty two");
        assert_eq!(say("1,000,000 and 3.5"), "one million and three point five");
        assert_eq!(say("the 21st of May 1999"), "the twenty first of may nineteen ninety nine");
        assert_eq!(say("$5 or 50%"), "five dollars or fifty percent");
        assert_eq!(say("2024"), "twenty twenty four");
        assert_eq!(say("2005"), "two thousand five");
        assert_eq!(say("-7"), "minus seven");
        assert_eq!(say("the 1990s"), "the nineteen nineties");
        assert_eq!(say("99999999999999999999"), "nine ".repeat(20).trim_end());
        assert_eq!(say("1905"), "nineteen oh five");
    }

    #[test]
    fn hyphens_caps_accents_and_disfluencies() {
        let t = Transcript::parse("Um, a well-known café, uh, near the NPC zorb-blaster").unwrap();
        assert_eq!(texts(&t), ["um", "a", "well-known", "cafe", "uh", "near", "the", "npc", "zorb", "blaster"]);
        assert_eq!(t.words[0].kind, WordKind::Disfluency);
        assert_eq!(t.words[4].kind, WordKind::Disfluency);
        assert_eq!(t.words[7].phones.iter().map(|p| p.name()).collect::<Vec<_>>().join(" "), "EH N P IY S IY");
        assert_eq!(t.words[8].kind, WordKind::Spoken(PhoneSource::Rules));
    }

    #[test]
    fn non_speech_and_inline_pronunciations() {
        let t = Transcript::parse("[laughs] Meet Zorblax{Z AO1 R B L AE2 K S} <cough> (sighs) and {M IY1 P}!").unwrap();
        assert_eq!(t.words[0].kind, WordKind::NonSpeech);
        assert_eq!(t.words[0].text, "laughs");
        assert_eq!(t.words[2].text, "zorblax");
        assert_eq!(t.words[2].kind, WordKind::Spoken(PhoneSource::Given));
        assert_eq!(t.words[2].phones.len(), 8);
        assert_eq!(t.words[3].kind, WordKind::NonSpeech);
        assert_eq!(t.words[4].text, "sighs");
        assert_eq!(t.words[6].text, "m iy1 p");
        assert_eq!(phones(&Transcript::parse("{M IY1 P}").unwrap()), "M IY P");
        assert!(matches!(Transcript::parse("Zorb{Z Q}"), Err(TranscriptError::BadPronunciation { ref phone, .. }) if phone == "Q"));
        assert!(matches!(Transcript::parse("[laughs"), Err(TranscriptError::Unclosed { open: '[', .. })));
        // a telephone prompt's star key is a symbol, not an unclosed stage direction
        let star = Transcript::parse("press * to go back").unwrap();
        let texts: Vec<&str> = star.words.iter().map(|w| w.text.as_str()).collect();
        assert_eq!(texts, ["press", "to", "go", "back"]);
        assert!(matches!(Transcript::parse("Zorb{Z AO"), Err(TranscriptError::Unclosed { open: '{', .. })));
    }

    #[test]
    fn degenerate_texts_are_typed_errors_or_documented_results() {
        assert_eq!(Transcript::parse(""), Err(TranscriptError::Empty));
        assert_eq!(Transcript::parse(" \n\t "), Err(TranscriptError::Empty));
        assert_eq!(Transcript::parse("... ?! -- ,,; ()").map(|_| ()).unwrap_err(), TranscriptError::NoWords);
        assert_eq!(Transcript::parse("!!! ?? ..."), Err(TranscriptError::NoWords));
        let long = "word ".repeat(100_000);
        let started = std::time::Instant::now();
        assert!(matches!(Transcript::parse(&long), Err(TranscriptError::TooLong { max: MAX_WORDS, .. })));
        assert!(started.elapsed().as_secs_f64() < 5.0);
        let just_under = "word ".repeat(MAX_WORDS);
        assert_eq!(Transcript::parse(&just_under).unwrap().words.len(), MAX_WORDS);
        let foreign = Transcript::parse("Привет мир, 你好 ok").unwrap();
        assert_eq!(foreign.words.len(), 4);
        assert!(foreign.words[..3].iter().all(|w| w.kind == WordKind::Unpronounceable && w.phones.is_empty()));
        assert_eq!(foreign.words[3].kind, WordKind::Spoken(PhoneSource::Dictionary));
        // symbols alone are non-speech noise, not words
        assert_eq!(Transcript::parse("[silence]").unwrap().words[0].kind, WordKind::NonSpeech);
    }

    /// Issue 19: each language's lexicon, elisions, numbers, fillers, inline IPA and a word in
    /// another script.
    #[test]
    fn scripts_in_other_languages() {
        let words = |t: &Transcript| t.words.iter().map(|w| w.text.as_str()).collect::<Vec<_>>().join(" ");
        let fr = Transcript::parse_in("L'homme qu'Aurélien voit, c'est aujourd'hui: 21 euros, euh, 3,5%.", Language::French).unwrap();
        // whole when the lexicon has the elided pair (l'homme), split at the apostrophe when not
        assert_eq!(words(&fr), "l'homme qu' aurélien voit c'est aujourd'hui vingt et un euros euh trois virgule cinq pour cent");
        assert_eq!(fr.words[1].phones.iter().map(|p| p.name()).collect::<Vec<_>>(), ["K"], "qu' is k");
        assert_eq!(fr.words.iter().find(|w| w.text == "euh").unwrap().kind, WordKind::Disfluency);
        assert!(fr.words.iter().all(|w| !w.phones.is_empty()), "{fr:?}");
        let es = Transcript::parse_in("¡Hola! Tengo 1.500 pesos y 45 años.", Language::Spanish).unwrap();
        assert_eq!(words(&es), "hola tengo mil quinientos pesos y cuarenta y cinco años");
        // Spanish b and d between vowels are approximants: the lips do not close for lobo's b,
        // they do after a pause or a nasal (un beso, Bueno)
        assert_eq!(phones(&Transcript::parse_in("lobo", Language::Spanish).unwrap()), "L OW V OW");
        assert_eq!(phones(&Transcript::parse_in("nada", Language::Spanish).unwrap()), "N AA DH AA");
        assert_eq!(phones(&Transcript::parse_in("Bueno, un beso", Language::Spanish).unwrap()), "B W EY N OW UW N B EY S OW");
        assert_eq!(phones(&Transcript::parse_in("la boca", Language::Spanish).unwrap()), "L AA V OW K AA");
        // the tap is its own phone (DX), the trill is R
        assert_eq!(phones(&Transcript::parse_in("pero", Language::Spanish).unwrap()), "P EY DX OW");
        assert_eq!(phones(&Transcript::parse_in("perro", Language::Spanish).unwrap()), "P EY R OW");
        let de = Transcript::parse_in("Äh, wie geht's? Über 21 Brücken, ähm.", Language::German).unwrap();
        assert_eq!(words(&de), "äh wie geht 's über ein und zwanzig brücken ähm");
        let it = Transcript::parse_in("Dell'arte, un po' di 23 pizze.", Language::Italian).unwrap();
        assert_eq!(words(&it), "dell' arte un po di ventitré pizze");
        let pt = Transcript::parse_in("Não sei, hã, são 2010 coisas.", Language::Portuguese).unwrap();
        assert_eq!(words(&pt), "não sei hã são dois mil e dez coisas");
        // Portuguese: the stressed /a/ opens (not before a nasal, not in a clitic), and European
        // Portuguese closes unstressed /o/ and final -e and keeps t d plain before [i]
        let pt = |text: &str, language: Language| phones(&Transcript::parse_in(text, language).unwrap());
        assert_eq!(pt("casa", Language::BrazilianPortuguese), "K AA Z AH");
        assert_eq!(pt("casado", Language::BrazilianPortuguese), "K AA Z AA D UW");
        assert_eq!(pt("casado", Language::Portuguese), "K AH Z AA D UW");
        assert_eq!(pt("está", Language::BrazilianPortuguese), "EY S T AA");
        assert_eq!(pt("cama", Language::BrazilianPortuguese), "K AH M AH");
        assert_eq!(pt("a casa da mãe", Language::BrazilianPortuguese), "AH K AA Z AH D AH M AH Y");
        assert_eq!(pt("bonito", Language::BrazilianPortuguese), "B OW N IY T UW");
        assert_eq!(pt("bonito", Language::Portuguese), "B UW N IY T UW");
        assert_eq!(pt("almoçar", Language::Portuguese), "AH W M UW S AA R");
        assert_eq!(pt("obrigado", Language::Portuguese), "OW B DX IY G AA D UW");
        assert_eq!(pt("noite", Language::BrazilianPortuguese), "N OW Y T SH IY");
        assert_eq!(pt("noite", Language::Portuguese), "N OW Y T IH");
        // a nasal vowel closed by a spelled m or n ends in a nasal consonant made where the next
        // sound is; a nasal vowel written with a tilde, or an m or n that starts the next
        // syllable (cama, manhã), adds none
        assert_eq!(pt("comprou", Language::Portuguese), "K UW M P DX OW W");
        assert_eq!(pt("um copo", Language::Portuguese), "UW NG K OW P UW");
        assert_eq!(pt("branca", Language::Portuguese), "B DX AH NG K AH");
        assert_eq!(pt("cansado", Language::Portuguese), "K AH N S AA D UW");
        assert_eq!(pt("cama", Language::Portuguese), "K AH M AH");
        assert_eq!(pt("manhã", Language::Portuguese), "M AH N AH");
        assert_eq!(pt("também", Language::Portuguese), "T AH M B EY Y NG");
        assert_eq!(pt("comprou", Language::BrazilianPortuguese), "K OW M P DX OW W");
        // a hiatus (dia) or a lexicon slip (aqui ɐ k j) leaves the word as the lexicon has it
        assert_eq!(pt("aqui", Language::Portuguese), pt("aqui", Language::BrazilianPortuguese));
        // the lips close for the bilabials of each language, and the rounded front vowel rounds
        assert_eq!(phones(&Transcript::parse_in("bonjour", Language::French).unwrap()), "B AO ZH UW R");
        assert_eq!(phones(&Transcript::parse_in("tu", Language::French).unwrap()), "T UW");
        // inline IPA, and a word in another script is unpronounceable, not guessed
        let named = Transcript::parse_in("Voici Nguyen{ŋ u j ɛ n} et Москва.", Language::French).unwrap();
        assert_eq!(named.words[1].kind, WordKind::Spoken(PhoneSource::Given));
        assert_eq!(phones(&Transcript { words: vec![named.words[1].clone()], language: Language::French }), "NG UW Y EH N");
        assert_eq!(named.words[3].kind, WordKind::Unpronounceable);
        assert!(matches!(Transcript::parse_in("x{ʘ}", Language::French), Err(TranscriptError::BadPronunciation { .. })));
        // English is unchanged by the language path
        assert_eq!(Transcript::parse_in("Don't!", Language::English).unwrap(), Transcript::parse("Don't!").unwrap());
    }
}
