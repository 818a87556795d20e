//! The phone inventory over IPA (`assets/lipsync/ipa_phones.tsv`): every phone of the supported
//! languages' pronunciations with the ARPAbet phone(s) whose mouth shape, jaw openness and
//! lip-reading class are nearest. It is the one map from a language's phones to the mouth: the
//! lexicons of languages other than English store IPA, and their phones and letter-to-sound
//! outputs become the alignment's phones through it (English keeps CMUdict's ARPAbet as is).
//! Imports only `phones`' phone type.

use std::sync::OnceLock;

use super::phones::Phone;

const TABLE: &str = include_str!("../../assets/lipsync/ipa_phones.tsv");

/// Marks removed before lookup: primary and secondary stress, length, non-syllabic, tie bar.
const MARKS: [char; 5] = ['ˈ', 'ˌ', 'ː', '\u{032F}', '\u{0361}'];

/// The table writes these nasal vowels precomposed (NFC); text may hold them as a vowel and a
/// combining tilde.
const PRECOMPOSED: [(char, char); 5] = [('a', 'ã'), ('e', 'ẽ'), ('i', 'ĩ'), ('o', 'õ'), ('u', 'ũ')];

/// `text` without marks, with a vowel and a combining tilde composed where the table does.
fn clean(text: &str) -> Vec<char> {
    let mut out: Vec<char> = Vec::with_capacity(text.len());
    for c in text.chars().filter(|c| !MARKS.contains(c)) {
        if c == '\u{0303}'
            && let Some(last) = out.last_mut()
            && let Some(&(_, composed)) = PRECOMPOSED.iter().find(|(base, _)| base == last)
        {
            *last = composed;
            continue;
        }
        out.push(c);
    }
    out
}

/// One phone of the inventory.
#[derive(Clone, Debug, PartialEq)]
pub struct IpaPhone {
    /// Its IPA symbol (marks removed), e.g. `"y"`, `"ɑ̃"`, `"ts"`.
    pub symbol: String,
    /// The ARPAbet phones the mouth shows for it (none for the glottal stop, two for `ts`).
    pub mouth: Vec<Phone>,
    /// What it is, with an example.
    pub description: String,
}

/// The inventory, read once from the shipped table.
pub fn inventory() -> &'static [IpaPhone] {
    static INVENTORY: OnceLock<Vec<IpaPhone>> = OnceLock::new();
    INVENTORY.get_or_init(|| {
        let mut phones: Vec<IpaPhone> = Vec::new();
        for line in TABLE.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
            let mut fields = line.split('\t');
            let (Some(symbol), Some(arpabet), description) = (fields.next(), fields.next(), fields.next()) else { continue };
            // every entry parses (a unit test checks the shipped table); a bad one is left out
            let mouth: Option<Vec<Phone>> = arpabet.split_whitespace().filter(|p| *p != "-").map(Phone::parse).collect();
            if let Some(mouth) = mouth {
                phones.push(IpaPhone { symbol: symbol.to_string(), mouth, description: description.unwrap_or("").to_string() });
            }
        }
        phones
    })
}

/// The inventory's phone for one IPA symbol (marks are removed first).
pub fn phone(symbol: &str) -> Option<&'static IpaPhone> {
    let clean: String = clean(symbol).into_iter().collect();
    inventory().iter().find(|p| p.symbol == clean)
}

/// An IPA text as inventory phones, longest match first, whitespace separating nothing but
/// words (`"ʒə sɥi"`, `"ˈkaːzɐ"`); the first text it cannot read is the error.
pub fn parse(text: &str) -> Result<Vec<&'static IpaPhone>, String> {
    let clean = clean(text);
    let longest = inventory().iter().map(|p| p.symbol.chars().count()).max().unwrap_or(1);
    let mut out = Vec::new();
    let mut i = 0;
    'next: while i < clean.len() {
        if clean[i].is_whitespace() {
            i += 1;
            continue;
        }
        for n in (1..=longest.min(clean.len() - i)).rev() {
            let candidate: String = clean[i..i + n].iter().collect();
            if let Some(p) = inventory().iter().find(|p| p.symbol == candidate) {
                out.push(p);
                i += n;
                continue 'next;
            }
        }
        return Err(clean[i..].iter().take_while(|c| !c.is_whitespace()).collect());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lipsync::phones::{PhoneGroup, allowed_shapes, is_closed, phone_openness, primary_shape};

    fn mouth(symbol: &str) -> Vec<&'static str> {
        phone(symbol).unwrap_or_else(|| panic!("{symbol} is not in the inventory")).mouth.iter().map(|p| p.name()).collect()
    }

    #[test]
    fn every_line_of_the_shipped_table_is_a_phone() {
        let lines = TABLE.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()).count();
        assert_eq!(inventory().len(), lines, "a line of ipa_phones.tsv does not parse");
        let mut symbols: Vec<&str> = inventory().iter().map(|p| p.symbol.as_str()).collect();
        symbols.sort();
        symbols.dedup();
        assert_eq!(symbols.len(), inventory().len(), "a symbol is listed twice");
        for p in inventory() {
            assert!(!p.description.is_empty(), "{} has no description", p.symbol);
            assert!(p.mouth.len() <= 2);
        }
    }

    #[test]
    fn the_mouth_follows_the_phone_not_the_spelling() {
        // rounded front vowels round the lips
        for v in ["y", "ʏ", "ø", "œ", "ɥ"] {
            let shapes = allowed_shapes(mouth(v)[0]).unwrap();
            assert!(shapes.contains('E') || shapes.contains('F'), "{v}: {shapes}");
        }
        // nasal vowels keep their oral vowel's shape
        for (nasal, oral) in [("ɑ̃", "ɑ"), ("ɔ̃", "ɔ"), ("ɛ̃", "ɛ"), ("õ", "o"), ("ẽ", "e"), ("ɐ̃", "ɐ"), ("ũ", "u"), ("ĩ", "i")] {
            assert_eq!(mouth(nasal), mouth(oral), "{nasal}");
        }
        // approximants, taps and the labiodental nasal never close the lips; bilabials do
        for c in ["β", "ɱ", "ɾ", "ð", "ɣ", "ʝ", "w"] {
            assert!(mouth(c).iter().all(|p| !is_closed(primary_shape(p))), "{c}: {:?}", mouth(c));
        }
        for c in ["p", "b", "m"] {
            assert!(is_closed(primary_shape(mouth(c)[0])), "{c}");
        }
        // the tap is its own phone: drawn as D, heard as a brief R (the trill is R)
        assert_eq!(mouth("ɾ"), ["DX"]);
        assert_eq!(mouth("r"), ["R"]);
        assert_eq!(allowed_shapes("DX"), allowed_shapes("D"));
        assert_eq!(primary_shape("DX"), primary_shape("D"));
        assert_eq!(phone_openness("DX"), phone_openness("D"));
        assert_eq!(PhoneGroup::of_phone("DX"), PhoneGroup::Rhotic);
        assert!(!PhoneGroup::Rhotic.phones().contains(&"DX"), "the no-transcript decision table stays English's");
        assert_eq!(mouth("ʔ"), Vec::<&str>::new());
        assert_eq!(mouth("ts"), ["T", "S"]);
        assert_eq!(mouth("ˈaː"), mouth("a"), "marks are removed");
    }

    #[test]
    fn ipa_text_is_read_longest_match_first() {
        let symbols = |t: &str| parse(t).unwrap().iter().map(|p| p.symbol.as_str()).collect::<Vec<_>>().join(" ");
        assert_eq!(symbols("ʒə sɥi"), "ʒ ə s ɥ i");
        assert_eq!(symbols("ˈtsaɪ̯t"), "ts aɪ t");
        assert_eq!(symbols("bɔ̃ʒuʁ"), "b ɔ̃ ʒ u ʁ");
        assert_eq!(symbols("u\u{303}"), "ũ", "a decomposed nasal vowel is the table's precomposed one");
        assert_eq!(parse("ab§c"), Err("§c".to_string()));
        assert!(parse("").unwrap().is_empty());
    }
}
