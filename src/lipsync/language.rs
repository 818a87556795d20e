//! [`Language`]: the language a voice line is spoken in, from its BCP-47 tag. It chooses the
//! script's lexicon and letter-to-sound rules (English: CMUdict; French, Spanish, German, Italian,
//! Portuguese: gruut's Wiktionary lexicons in IPA) and its spelling rules (numbers, elisions,
//! filled pauses). Portuguese comes in two: European (`pt`, `pt-PT`) and Brazilian (`pt-BR`),
//! which share the lexicon and differ in its vowels. Any other tag is a typed error naming the supported ones rather than a script
//! silently read with another language's spelling. Imports nothing of the crate.

/// The language of a voice line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Language {
    /// English (CMUdict pronunciations, ARPAbet phones).
    #[default]
    English,
    /// French (`fr`).
    French,
    /// Spanish (`es`).
    Spanish,
    /// German (`de`).
    German,
    /// Italian (`it`).
    Italian,
    /// European Portuguese (`pt`, `pt-PT`: unstressed vowels reduced, `t` and `d` never
    /// palatalised, as espeak-ng's `pt` voice and Steam's "Portuguese" speak it).
    Portuguese,
    /// Brazilian Portuguese (`pt-BR`).
    BrazilianPortuguese,
}

/// A language tag that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LanguageError {
    /// The tag is not of the form BCP-47 gives (`en`, `en-GB`): letters and digits in subtags of
    /// one to eight, joined by `-`, the first of two or three letters.
    #[error("{tag:?} is not a language tag: give a BCP-47 tag such as \"en\" or \"en-GB\"")]
    Malformed {
        /// The tag as given.
        tag: String,
    },
    /// The tag names a language this crate has no pronunciations for.
    #[error("the language {tag:?} is not supported; supported: {}", Language::SUPPORTED.join(", "))]
    Unsupported {
        /// The tag as given.
        tag: String,
    },
}

impl Language {
    /// The tags of the supported languages ([`Language::tag`]).
    pub const SUPPORTED: &'static [&'static str] = &["en", "fr", "es", "de", "it", "pt", "pt-BR"];

    /// Every supported language, in the order of [`Language::SUPPORTED`].
    pub const ALL: [Language; 7] = [
        Language::English,
        Language::French,
        Language::Spanish,
        Language::German,
        Language::Italian,
        Language::Portuguese,
        Language::BrazilianPortuguese,
    ];

    /// The language of a BCP-47 tag; the primary subtag decides (`en-GB` and `en-US` are
    /// English), but for Portuguese the region `BR` picks Brazilian; case-insensitively, and `_`
    /// is read as `-`.
    pub fn from_tag(tag: &str) -> Result<Language, LanguageError> {
        let normal = tag.trim().replace('_', "-").to_ascii_lowercase();
        let mut subtags = normal.split('-');
        let primary = subtags.next().unwrap_or_default();
        // a region is the first subtag of two letters or three digits after the primary (`pt-BR`,
        // `pt-Latn-BR`, `pt-076`: Brazil's UN M.49 code)
        let region = subtags.clone().find(|s| s.len() == 2 || (s.len() == 3 && s.bytes().all(|b| b.is_ascii_digit())));
        let well_formed = (2..=3).contains(&primary.len())
            && primary.bytes().all(|b| b.is_ascii_lowercase())
            && subtags.all(|s| (1..=8).contains(&s.len()) && s.bytes().all(|b| b.is_ascii_alphanumeric()));
        if !well_formed {
            return Err(LanguageError::Malformed { tag: tag.to_string() });
        }
        match primary {
            "en" | "eng" => Ok(Language::English),
            "fr" | "fra" | "fre" => Ok(Language::French),
            "es" | "spa" => Ok(Language::Spanish),
            "de" | "deu" | "ger" => Ok(Language::German),
            "it" | "ita" => Ok(Language::Italian),
            "pt" | "por" if matches!(region, Some("br" | "076")) => Ok(Language::BrazilianPortuguese),
            "pt" | "por" => Ok(Language::Portuguese),
            _ => Err(LanguageError::Unsupported { tag: tag.to_string() }),
        }
    }

    /// The language's BCP-47 primary subtag.
    pub fn tag(self) -> &'static str {
        match self {
            Language::English => "en",
            Language::French => "fr",
            Language::Spanish => "es",
            Language::German => "de",
            Language::Italian => "it",
            Language::Portuguese => "pt",
            Language::BrazilianPortuguese => "pt-BR",
        }
    }

    /// The language's English name, for menus.
    pub fn name(self) -> &'static str {
        match self {
            Language::English => "English",
            Language::French => "French",
            Language::Spanish => "Spanish",
            Language::German => "German",
            Language::Italian => "Italian",
            Language::Portuguese => "Portuguese",
            Language::BrazilianPortuguese => "Brazilian Portuguese",
        }
    }

    /// The language whose spelling rules (numbers, elisions, fillers) and lexicon this one uses:
    /// itself, but European Portuguese's for Brazilian.
    pub(crate) fn spelling(self) -> Language {
        match self {
            Language::BrazilianPortuguese => Language::Portuguese,
            other => other,
        }
    }
}

impl std::str::FromStr for Language {
    type Err = LanguageError;

    fn from_str(tag: &str) -> Result<Language, LanguageError> {
        Language::from_tag(tag)
    }
}

impl std::fmt::Display for Language {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.tag())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn english_tags_read_as_english() {
        for tag in ["en", "EN", "en-GB", "en_US", "eng", " en-Latn-US "] {
            assert_eq!(Language::from_tag(tag), Ok(Language::English), "{tag}");
        }
        assert_eq!(Language::English.to_string(), "en");
    }

    #[test]
    fn other_and_broken_tags_are_typed_errors() {
        assert!(matches!(Language::from_tag("nl-NL"), Err(LanguageError::Unsupported { .. })));
        let message = Language::from_tag("ru").unwrap_err().to_string();
        assert!(message.contains("\"ru\"") && message.contains("supported: en, fr, es, de, it, pt, pt-BR"), "{message}");
        for (language, tag) in Language::ALL.iter().zip(Language::SUPPORTED) {
            assert_eq!(Language::from_tag(tag), Ok(*language));
            assert_eq!(language.tag(), *tag);
        }
        assert_eq!(Language::from_tag("pt-BR"), Ok(Language::BrazilianPortuguese));
        assert_eq!(Language::from_tag("pt_br"), Ok(Language::BrazilianPortuguese));
        assert_eq!(Language::from_tag("pt-Latn-BR"), Ok(Language::BrazilianPortuguese));
        assert_eq!(Language::from_tag("pt-PT"), Ok(Language::Portuguese));
        assert_eq!(Language::from_tag("pt-AO"), Ok(Language::Portuguese));
        assert_eq!(Language::from_tag("pt-076"), Ok(Language::BrazilianPortuguese));
        assert_eq!(Language::from_tag("por-BR"), Ok(Language::BrazilianPortuguese));
        assert_eq!(Language::from_tag("fr_CA"), Ok(Language::French));
        for tag in ["", "e", "english", "en--GB", "12", "en-toolongsubtag", "é"] {
            assert!(matches!(Language::from_tag(tag), Err(LanguageError::Malformed { .. })), "{tag}");
        }
    }
}
