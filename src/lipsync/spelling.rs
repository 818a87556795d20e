//! Spelling rules, for `transcript`: numbers as words in every supported language ([`numeral`]:
//! English with its years, ordinals, `$` and plurals; the others with their own grouping and
//! decimal marks), elided articles and pronouns (French `l'`, `qu'`, Italian `dell'`), and each
//! language's filled pauses. Imports only `language`.

use super::language::Language;

use Language::{French, German, Italian, Portuguese, Spanish};

/// Each language's filled pauses with their IPA (`None`: every language but English). Aligned when
/// heard, skipped when not; a unit test checks that every IPA here reads.
const FILLERS: &[(Option<Language>, &[&str], &str)] = &[
    (None, &["mm", "mmm", "hmm", "hm"], "m"),
    (Some(French), &["euh", "heu", "euhh"], "ø"),
    (Some(French), &["hum"], "œ m"),
    (Some(French), &["bah"], "b a"),
    (Some(Spanish), &["eh", "ehh"], "e"),
    (Some(Spanish), &["em", "emm", "ehm"], "e m"),
    (Some(German), &["äh", "ähh"], "ɛ"),
    (Some(German), &["ähm", "öhm"], "ɛ m"),
    (Some(German), &["öh"], "ø"),
    (Some(Italian), &["eh", "ehh"], "e"),
    (Some(Italian), &["ehm", "uhm"], "e m"),
    (Some(Portuguese), &["hã", "ahn"], "ɐ̃"),
    (Some(Portuguese), &["hum"], "ũ"),
    (Some(Portuguese), &["eh"], "e"),
];

/// Elided words before an apostrophe (`l'` in `l'homme`) whose sound the lexicon's letters would
/// not give, with their IPA.
const ELISIONS: &[(Language, &str, &str)] = &[
    (French, "l", "l"),
    (French, "d", "d"),
    (French, "j", "ʒ"),
    (French, "m", "m"),
    (French, "n", "n"),
    (French, "s", "s"),
    (French, "t", "t"),
    (French, "c", "s"),
    (French, "qu", "k"),
    (French, "jusqu", "ʒ y s k"),
    (French, "lorsqu", "l ɔ ʁ s k"),
    (French, "puisqu", "p ɥ i s k"),
    (French, "quelqu", "k ɛ l k"),
    (French, "presqu", "p ʁ ɛ s k"),
    (Italian, "l", "l"),
    (Italian, "d", "d"),
    (Italian, "c", "tʃ"),
    (Italian, "un", "u n"),
    (Italian, "dell", "d e l"),
    (Italian, "nell", "n e l"),
    (Italian, "all", "a l"),
    (Italian, "dall", "d a l"),
    (Italian, "sull", "s u l"),
    (Italian, "quell", "k w e l"),
    (Italian, "quest", "k w e s t"),
    (Italian, "bell", "b ɛ l"),
    (Italian, "po", "p ɔ"),
    (Portuguese, "d", "d"),
];

/// Clitics after an apostrophe that are not words of their own (German `geht's`), with their IPA.
const ENCLITICS: &[(Language, &str, &str)] = &[(German, "s", "s")];

/// A filled pause of `language` and its IPA.
pub(super) fn filler(language: Language, word: &str) -> Option<&'static str> {
    let language = language.spelling();
    FILLERS.iter().find(|(l, words, _)| l.is_none_or(|l| l == language) && words.contains(&word)).map(|(_, _, ipa)| *ipa)
}

/// The IPA of an elided word before an apostrophe (`l'` in `l'homme`, `qu'` in `qu'il`).
pub(super) fn elision(language: Language, prefix: &str) -> Option<&'static str> {
    let language = language.spelling();
    ELISIONS.iter().find(|(l, w, _)| *l == language && *w == prefix).map(|(_, _, ipa)| *ipa)
}

/// The IPA of a clitic after an apostrophe that is not a word of its own (German `geht's`).
pub(super) fn enclitic(language: Language, suffix: &str) -> Option<&'static str> {
    let language = language.spelling();
    ENCLITICS.iter().find(|(l, w, _)| *l == language && *w == suffix).map(|(_, _, ipa)| *ipa)
}

/// The words a numeric token (`42`, `3.5`, `1.500`, `-7%`, `$20`, `1990s`, `21st`) is read as in
/// `language`.
pub(super) fn numeral(language: Language, token: &str) -> Vec<String> {
    match language {
        Language::English => english_numeral(token),
        _ => other_numeral(language, token),
    }
}

/// Words of a numeric token in a language other than English: sign, digits with `.` between
/// groups of three, a decimal part after `,` (or after a `.` that does not group three digits),
/// `%`. A letter suffix (`1er`, `2º`) is not read.
fn other_numeral(language: Language, token: &str) -> Vec<String> {
    let (decimal_mark, percent_words, minus) = number_words(language);
    let mut out: Vec<String> = Vec::new();
    let mut rest = token;
    if let Some(r) = rest.strip_prefix('-') {
        out.push(minus.into());
        rest = r;
    }
    let percent = rest.ends_with('%');
    rest = rest.trim_end_matches('%');
    let end = rest.find(|c: char| !(c.is_ascii_digit() || c == '.' || c == ',')).unwrap_or(rest.len());
    let number = rest[..end].trim_end_matches(['.', ',']);
    let (integer, decimals) = match number.split_once(',') {
        Some((i, d)) => (i.replace('.', ""), d.replace(['.', ','], "")),
        None => {
            let groups: Vec<&str> = number.split('.').collect();
            if groups.len() > 1 && groups[1..].iter().all(|g| g.len() == 3) {
                (groups.concat(), String::new())
            } else {
                (groups[0].to_string(), groups[1..].concat())
            }
        }
    };
    let digits = |text: &str, out: &mut Vec<String>| {
        for d in text.bytes() {
            cardinal(language, (d - b'0') as u64, out);
        }
    };
    match integer.parse::<u64>() {
        Ok(v) => cardinal(language, v, &mut out),
        Err(_) => digits(&integer, &mut out),
    }
    if !decimals.is_empty() {
        out.push(decimal_mark.into());
        match decimals.parse::<u64>() {
            Ok(v) if decimals.len() <= 2 && !decimals.starts_with('0') => cardinal(language, v, &mut out),
            _ => digits(&decimals, &mut out),
        }
    }
    if percent {
        out.extend(percent_words.split(' ').map(String::from));
    }
    out
}


const ONES: [&str; 20] = [
    "zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven", "twelve", "thirteen",
    "fourteen", "fifteen", "sixteen", "seventeen", "eighteen", "nineteen",
];
const TENS: [&str; 10] = ["", "", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"];
const SCALES: [&str; 5] = ["", "thousand", "million", "billion", "trillion"];

/// Words of a whole number below 10^15 (digits read one by one beyond).
fn english_cardinal(n: u64, out: &mut Vec<String>) {
    if n >= 1_000_000_000_000_000 {
        for d in n.to_string().bytes() {
            out.push(ONES[(d - b'0') as usize].into());
        }
        return;
    }
    if n == 0 {
        out.push("zero".into());
        return;
    }
    let mut groups = Vec::new();
    let mut m = n;
    while m > 0 {
        groups.push((m % 1000) as usize);
        m /= 1000;
    }
    for (scale, &g) in groups.iter().enumerate().rev() {
        if g == 0 {
            continue;
        }
        below_thousand(g, out);
        if scale > 0 {
            out.push(SCALES[scale].into());
        }
    }
}

fn below_thousand(g: usize, out: &mut Vec<String>) {
    if g >= 100 {
        out.push(ONES[g / 100].into());
        out.push("hundred".into());
    }
    let r = g % 100;
    if r >= 20 {
        out.push(TENS[r / 10].into());
        if !r.is_multiple_of(10) {
            out.push(ONES[r % 10].into());
        }
    } else if r > 0 || g == 0 {
        out.push(ONES[r].into());
    }
}

fn ordinal_of(word: &str) -> String {
    match word {
        "one" => "first".into(),
        "two" => "second".into(),
        "three" => "third".into(),
        "five" => "fifth".into(),
        "eight" => "eighth".into(),
        "nine" => "ninth".into(),
        "twelve" => "twelfth".into(),
        w if w.ends_with('y') => format!("{}ieth", &w[..w.len() - 1]),
        w => format!("{w}th"),
    }
}

/// Words of a numeric token: `$`, sign, digits with `,` groups, a decimal part, `%`, and
/// ordinal (`st nd rd th`) or other letter suffixes (read as letters would be: `90s` as
/// "ninety s" is avoided by reading a trailing `s` as a plural).
fn english_numeral(token: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = token;
    let dollars = rest.starts_with('$');
    rest = rest.trim_start_matches('$');
    if let Some(r) = rest.strip_prefix('-') {
        out.push("minus".into());
        rest = r;
    }
    let percent = rest.ends_with('%');
    rest = rest.trim_end_matches('%');
    let digits_end = rest.find(|c: char| !(c.is_ascii_digit() || c == ',')).unwrap_or(rest.len());
    let (integer, mut tail) = rest.split_at(digits_end);
    let integer: String = integer.chars().filter(char::is_ascii_digit).collect();
    let mut decimals = "";
    if let Some(t) = tail.strip_prefix('.')
        && t.starts_with(|c: char| c.is_ascii_digit())
    {
        let end = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
        decimals = &t[..end];
        tail = &t[end..];
    }
    let value = integer.parse::<u64>().ok();
    let suffix = tail.to_ascii_lowercase();
    let start = out.len();
    // years: 1100-1999 and 2010-2099 as two pairs, when written without commas
    let year = value.filter(|&v| {
        integer.len() == 4
            && !rest.contains(',')
            && decimals.is_empty()
            && !dollars
            && !percent
            && (suffix.is_empty() || suffix == "s")
            && ((1100..2000).contains(&v) || (2010..2100).contains(&v))
    });
    match value {
        Some(v) if year.is_some() => {
            below_thousand((v / 100) as usize, &mut out);
            let r = (v % 100) as usize;
            if r == 0 {
                out.push("hundred".into());
            } else if r < 10 {
                out.push("oh".into());
                below_thousand(r, &mut out);
            } else {
                below_thousand(r, &mut out);
            }
        }
        Some(v) => english_cardinal(v, &mut out),
        None => {
            for d in integer.bytes() {
                out.push(ONES[(d - b'0') as usize].into());
            }
        }
    }
    if !decimals.is_empty() {
        out.push("point".into());
        for d in decimals.bytes() {
            out.push(ONES[(d - b'0') as usize].into());
        }
    }
    match suffix.as_str() {
        "st" | "nd" | "rd" | "th" if out.len() > start => {
            let last = out.pop().unwrap_or_default();
            out.push(ordinal_of(&last));
        }
        "s" if out.len() > start => {
            let last = out.pop().unwrap_or_default();
            out.push(if last.ends_with('y') { format!("{}ies", &last[..last.len() - 1]) } else { format!("{last}s") });
        }
        "" => {}
        other => out.extend(other.split(|c: char| !c.is_ascii_alphanumeric()).filter(|s| !s.is_empty()).map(String::from)),
    }
    if percent {
        out.push("percent".into());
    }
    if dollars {
        out.push(if value == Some(1) && decimals.is_empty() { "dollar".into() } else { "dollars".into() });
    }
    out
}

/// The words of a whole number below 10^12 in `language` (digits one by one beyond).
pub(super) fn cardinal(language: Language, n: u64, out: &mut Vec<String>) {
    if n >= 1_000_000_000_000 {
        for d in n.to_string().bytes() {
            cardinal(language, (d - b'0') as u64, out);
        }
        return;
    }
    let words = match language {
        Language::French => french(n),
        Language::Spanish => spanish(n),
        Language::German => german(n),
        Language::Italian => italian(n),
        Language::Portuguese | Language::BrazilianPortuguese => portuguese(n),
        Language::English => {
            english_cardinal(n, out);
            return;
        }
    };
    out.extend(words.split([' ', '-']).filter(|w| !w.is_empty()).map(String::from));
}

/// `(decimal separator word, percent words, minus word)` of `language`.
pub(super) fn number_words(language: Language) -> (&'static str, &'static str, &'static str) {
    match language {
        Language::French => ("virgule", "pour cent", "moins"),
        Language::Spanish => ("coma", "por ciento", "menos"),
        Language::German => ("komma", "prozent", "minus"),
        Language::Italian => ("virgola", "per cento", "meno"),
        Language::Portuguese | Language::BrazilianPortuguese => ("vírgula", "por cento", "menos"),
        Language::English => ("point", "percent", "minus"),
    }
}

/// Splits `n` into (billions, millions, thousands, rest) groups of three digits.
fn groups(n: u64) -> [u64; 4] {
    [n / 1_000_000_000, n / 1_000_000 % 1000, n / 1000 % 1000, n % 1000]
}

/// The billions and millions of `n` as words: each group's `one` form ("un milliard") or its
/// count read by `below_thousand` and the plural.
fn large_scales(n: u64, names: [(&str, &str); 2], below_thousand: impl Fn(u64) -> String) -> Vec<String> {
    let [b, m, _, _] = groups(n);
    let mut parts = Vec::new();
    for (g, (one, many)) in [b, m].into_iter().zip(names) {
        match g {
            0 => {}
            1 => parts.push(one.to_string()),
            _ => parts.push(format!("{} {many}", below_thousand(g))),
        }
    }
    parts
}

fn french(n: u64) -> String {
    const ONES: [&str; 17] =
        ["zéro", "un", "deux", "trois", "quatre", "cinq", "six", "sept", "huit", "neuf", "dix", "onze", "douze", "treize", "quatorze", "quinze", "seize"];
    const TENS: [&str; 7] = ["", "dix", "vingt", "trente", "quarante", "cinquante", "soixante"];
    fn below_hundred(n: u64) -> String {
        let n = n as usize;
        match n {
            0..=16 => ONES[n].into(),
            17..=19 => format!("dix {}", ONES[n - 10]),
            20..=69 => match n % 10 {
                0 => TENS[n / 10].into(),
                1 => format!("{} et un", TENS[n / 10]),
                u => format!("{} {}", TENS[n / 10], ONES[u]),
            },
            70..=79 => if n == 71 { "soixante et onze".into() } else { format!("soixante {}", below_hundred(n as u64 - 60)) },
            80 => "quatre vingts".into(),
            _ => format!("quatre vingt {}", below_hundred(n as u64 - 80)),
        }
    }
    fn below_thousand(n: u64) -> String {
        let (h, r) = (n / 100, n % 100);
        let hundreds = match h {
            0 => String::new(),
            1 => "cent".into(),
            _ if r == 0 => format!("{} cents", ONES[h as usize]),
            _ => format!("{} cent", ONES[h as usize]),
        };
        match (hundreds.is_empty(), r) {
            (true, _) => below_hundred(r),
            (false, 0) => hundreds,
            (false, _) => format!("{hundreds} {}", below_hundred(r)),
        }
    }
    if n == 0 {
        return ONES[0].into();
    }
    let [_, _, t, r] = groups(n);
    let mut parts = large_scales(n, [("un milliard", "milliards"), ("un million", "millions")], below_thousand);
    match t {
        0 => {}
        1 => parts.push("mille".into()),
        _ => parts.push(format!("{} mille", below_thousand(t).trim_end_matches('s'))),
    }
    if r > 0 {
        parts.push(below_thousand(r));
    }
    parts.join(" ")
}

fn spanish(n: u64) -> String {
    const ONES: [&str; 30] = [
        "cero", "uno", "dos", "tres", "cuatro", "cinco", "seis", "siete", "ocho", "nueve", "diez", "once", "doce", "trece", "catorce",
        "quince", "dieciséis", "diecisiete", "dieciocho", "diecinueve", "veinte", "veintiuno", "veintidós", "veintitrés",
        "veinticuatro", "veinticinco", "veintiséis", "veintisiete", "veintiocho", "veintinueve",
    ];
    const TENS: [&str; 10] = ["", "", "", "treinta", "cuarenta", "cincuenta", "sesenta", "setenta", "ochenta", "noventa"];
    const HUNDREDS: [&str; 10] =
        ["", "ciento", "doscientos", "trescientos", "cuatrocientos", "quinientos", "seiscientos", "setecientos", "ochocientos", "novecientos"];
    fn below_thousand(n: u64) -> String {
        let (h, r) = ((n / 100) as usize, (n % 100) as usize);
        let rest = match r {
            0 => String::new(),
            1..=29 => ONES[r].into(),
            _ if r % 10 == 0 => TENS[r / 10].into(),
            _ => format!("{} y {}", TENS[r / 10], ONES[r % 10]),
        };
        match (h, r) {
            (0, _) => rest,
            (1, 0) => "cien".into(),
            (_, 0) => HUNDREDS[h].into(),
            _ => format!("{} {rest}", HUNDREDS[h]),
        }
    }
    // "uno" shortens to "un" before a noun such as mil or millones
    let short = |g: u64| {
        let words = below_thousand(g);
        if let Some(stem) = words.strip_suffix("veintiuno") {
            format!("{stem}veintiún")
        } else if let Some(stem) = words.strip_suffix("uno") {
            format!("{stem}un")
        } else {
            words
        }
    };
    if n == 0 {
        return ONES[0].into();
    }
    let [b, m, t, r] = groups(n);
    let millions = b * 1000 + m;
    let mut parts = Vec::new();
    match millions {
        0 => {}
        1 => parts.push("un millón".to_string()),
        _ => {
            let mut words = Vec::new();
            if millions >= 1000 {
                words.push(if millions / 1000 == 1 { "mil".to_string() } else { format!("{} mil", short(millions / 1000)) });
            }
            if millions % 1000 > 0 {
                words.push(short(millions % 1000));
            }
            parts.push(format!("{} millones", words.join(" ")));
        }
    }
    match t {
        0 => {}
        1 => parts.push("mil".into()),
        _ => parts.push(format!("{} mil", short(t))),
    }
    if r > 0 {
        parts.push(below_thousand(r));
    }
    parts.join(" ")
}

fn german(n: u64) -> String {
    const ONES: [&str; 20] = [
        "null", "eins", "zwei", "drei", "vier", "fünf", "sechs", "sieben", "acht", "neun", "zehn", "elf", "zwölf", "dreizehn",
        "vierzehn", "fünfzehn", "sechzehn", "siebzehn", "achtzehn", "neunzehn",
    ];
    const TENS: [&str; 10] = ["", "", "zwanzig", "dreißig", "vierzig", "fünfzig", "sechzig", "siebzig", "achtzig", "neunzig"];
    // the parts of a compound are separate words so that the lexicon finds each
    fn below_thousand(n: u64, final_eins: bool) -> String {
        let (h, r) = ((n / 100) as usize, (n % 100) as usize);
        let unit = |u: usize| if u == 1 { "ein" } else { ONES[u] };
        let rest = match r {
            0 => String::new(),
            1 if final_eins => "eins".into(),
            1 => "ein".into(),
            2..=19 => ONES[r].into(),
            _ if r % 10 == 0 => TENS[r / 10].into(),
            _ => format!("{} und {}", unit(r % 10), TENS[r / 10]),
        };
        match h {
            0 => rest,
            _ => format!("{} hundert {rest}", unit(h)),
        }
    }
    if n == 0 {
        return ONES[0].into();
    }
    let [_, _, t, r] = groups(n);
    let mut parts = large_scales(n, [("eine milliarde", "milliarden"), ("eine million", "millionen")], |g| below_thousand(g, false));
    if t > 0 {
        parts.push(format!("{} tausend", below_thousand(t, false)));
    }
    if r > 0 {
        parts.push(below_thousand(r, true));
    }
    parts.join(" ")
}

fn italian(n: u64) -> String {
    const ONES: [&str; 20] = [
        "zero", "uno", "due", "tre", "quattro", "cinque", "sei", "sette", "otto", "nove", "dieci", "undici", "dodici", "tredici",
        "quattordici", "quindici", "sedici", "diciassette", "diciotto", "diciannove",
    ];
    const TENS: [&str; 10] = ["", "", "venti", "trenta", "quaranta", "cinquanta", "sessanta", "settanta", "ottanta", "novanta"];
    fn below_hundred(r: usize) -> String {
        match r {
            0..=19 => ONES[r].into(),
            _ => {
                let (t, u) = (TENS[r / 10], r % 10);
                match u {
                    0 => t.into(),
                    // the tens lose their vowel before uno and otto
                    1 | 8 => format!("{}{}", &t[..t.len() - 1], ONES[u]),
                    3 => format!("{t}tré"),
                    _ => format!("{t}{}", ONES[u]),
                }
            }
        }
    }
    fn below_thousand(n: u64) -> String {
        let (h, r) = ((n / 100) as usize, (n % 100) as usize);
        let rest = if r == 0 { String::new() } else { below_hundred(r) };
        match h {
            0 => rest,
            1 => format!("cento{rest}"),
            _ => format!("{}cento{rest}", ONES[h]),
        }
    }
    if n == 0 {
        return ONES[0].into();
    }
    let [_, _, t, r] = groups(n);
    let mut parts = large_scales(n, [("un miliardo", "miliardi"), ("un milione", "milioni")], below_thousand);
    match t {
        0 => {}
        1 => parts.push("mille".into()),
        _ => parts.push(format!("{}mila", below_thousand(t))),
    }
    if r > 0 {
        parts.push(below_thousand(r));
    }
    parts.join(" ")
}

fn portuguese(n: u64) -> String {
    const ONES: [&str; 20] = [
        "zero", "um", "dois", "três", "quatro", "cinco", "seis", "sete", "oito", "nove", "dez", "onze", "doze", "treze", "catorze",
        "quinze", "dezesseis", "dezessete", "dezoito", "dezenove",
    ];
    const TENS: [&str; 10] = ["", "", "vinte", "trinta", "quarenta", "cinquenta", "sessenta", "setenta", "oitenta", "noventa"];
    const HUNDREDS: [&str; 10] =
        ["", "cento", "duzentos", "trezentos", "quatrocentos", "quinhentos", "seiscentos", "setecentos", "oitocentos", "novecentos"];
    fn below_thousand(n: u64) -> String {
        let (h, r) = ((n / 100) as usize, (n % 100) as usize);
        let rest = match r {
            0 => String::new(),
            1..=19 => ONES[r].into(),
            _ if r % 10 == 0 => TENS[r / 10].into(),
            _ => format!("{} e {}", TENS[r / 10], ONES[r % 10]),
        };
        match (h, r) {
            (0, _) => rest,
            (1, 0) => "cem".into(),
            (_, 0) => HUNDREDS[h].into(),
            _ => format!("{} e {rest}", HUNDREDS[h]),
        }
    }
    if n == 0 {
        return ONES[0].into();
    }
    let [_, _, t, r] = groups(n);
    let mut parts = large_scales(n, [("um bilhão", "bilhões"), ("um milhão", "milhões")], below_thousand);
    match t {
        0 => {}
        1 => parts.push("mil".into()),
        _ => parts.push(format!("{} mil", below_thousand(t))),
    }
    if r > 0 {
        if !parts.is_empty() && (r < 100 || r % 100 == 0) {
            parts.push("e".into());
        }
        parts.push(below_thousand(r));
    }
    parts.join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn say(language: Language, n: u64) -> String {
        let mut out = Vec::new();
        cardinal(language, n, &mut out);
        out.join(" ")
    }

    #[test]
    fn numbers_in_each_language() {
        use Language::*;
        let cases = [
            (French, 21, "vingt et un"),
            (French, 71, "soixante et onze"),
            (French, 80, "quatre vingts"),
            (French, 97, "quatre vingt dix sept"),
            (French, 200, "deux cents"),
            (French, 2024, "deux mille vingt quatre"),
            (French, 1_000_000, "un million"),
            (Spanish, 16, "dieciséis"),
            (Spanish, 45, "cuarenta y cinco"),
            (Spanish, 100, "cien"),
            (Spanish, 101, "ciento uno"),
            (Spanish, 21_000, "veintiún mil"),
            (Spanish, 1999, "mil novecientos noventa y nueve"),
            (Spanish, 3_000_000, "tres millones"),
            (German, 1, "eins"),
            (German, 21, "ein und zwanzig"),
            (German, 101, "ein hundert eins"),
            (German, 1984, "ein tausend neun hundert vier und achtzig"),
            (German, 2_000_000, "zwei millionen"),
            (Italian, 21, "ventuno"),
            (Italian, 23, "ventitré"),
            (Italian, 38, "trentotto"),
            (Italian, 1999, "mille novecentonovantanove"),
            (Italian, 3000, "tremila"),
            (Portuguese, 21, "vinte e um"),
            (Portuguese, 100, "cem"),
            (Portuguese, 123, "cento e vinte e três"),
            (Portuguese, 2010, "dois mil e dez"),
            (Portuguese, 0, "zero"),
        ];
        for (language, n, expected) in cases {
            assert_eq!(say(language, n), expected, "{language:?} {n}");
        }
        assert_eq!(say(French, 1_000_000_000_000), "un zéro zéro zéro zéro zéro zéro zéro zéro zéro zéro zéro zéro");
    }

    /// Every IPA of the tables reads, to at least one phone (the transcript's words take their
    /// phones from them).
    #[test]
    fn every_table_ipa_reads() {
        let ipa = FILLERS.iter().map(|(_, _, i)| *i).chain(ELISIONS.iter().chain(ENCLITICS).map(|(_, _, i)| *i));
        for text in ipa {
            let phones = crate::lipsync::ipa::parse(text).unwrap_or_else(|e| panic!("{text:?}: {e:?} is not in the inventory"));
            assert!(phones.iter().any(|p| !p.mouth.is_empty()), "{text:?}");
        }
    }

    #[test]
    fn elisions_and_fillers() {
        assert_eq!(elision(Language::French, "qu"), Some("k"));
        assert_eq!(elision(Language::Italian, "dell"), Some("d e l"));
        assert_eq!(elision(Language::Spanish, "l"), None);
        assert_eq!(filler(Language::French, "euh"), Some("ø"));
        assert_eq!(filler(Language::German, "ähm"), Some("ɛ m"));
        assert_eq!(filler(Language::Spanish, "este"), None, "a real word is never a filler");
    }
}
