//! The phone vocabulary shared by training, decoding, alignment and scoring: ARPAbet phones, the
//! [`PhoneGroup`]s the classifier predicts, the mouth shapes each phone allows (Rhubarb 1.14's
//! context-free rules, as in the shared benchmark protocol (README, Benchmarks), section 2), the jaw openness tables of the metric, and
//! phone alignments (timed [`PhoneInterval`]s, their TSV form and per-frame labels).

use crate::face::MouthShape;

use super::features::FRAME_SECONDS;

/// ARPAbet phones in the asset's index order: CMUdict's 39, then the tap `DX` (TIMIT's flap: es
/// `pero`, pt `branco`), which CMUdict does not write but the other languages' pronunciations
/// need (it sounds like a brief R, and the mouth shows it as a D).
pub const ARPABET: [&str; 40] = [
    "AA", "AE", "AH", "AO", "AW", "AY", "B", "CH", "D", "DH", "EH", "ER", "EY", "F", "G", "HH", "IH", "IY", "JH", "K", "L", "M",
    "N", "NG", "OW", "OY", "P", "R", "S", "SH", "T", "TH", "UH", "UW", "V", "W", "Y", "Z", "ZH", "DX",
];

/// One phone of a pronunciation: an ARPAbet phone with an optional stress mark.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Phone(u8);

impl Phone {
    /// From the asset's byte (`index * 4 + stress`, stress 3 = none); `None` when out of range.
    pub fn from_code(code: u8) -> Option<Phone> {
        ((code / 4) < ARPABET.len() as u8).then_some(Phone(code))
    }

    /// Parses `AH`, `ah0`, `EY1`: a CMUdict phone with an optional stress digit 0-2.
    pub fn parse(text: &str) -> Option<Phone> {
        let (name, stress) = match text.as_bytes().last() {
            Some(d @ b'0'..=b'2') => (&text[..text.len() - 1], d - b'0'),
            _ => (text, 3),
        };
        let index = ARPABET.iter().position(|p| p.eq_ignore_ascii_case(name))?;
        Some(Phone(index as u8 * 4 + stress))
    }

    /// The asset's byte: ARPAbet index (see [`ARPABET`]) times 4 plus stress (3 = none).
    pub fn code(self) -> u8 {
        self.0
    }

    /// The phone without stress, e.g. `"AH"`.
    pub fn name(self) -> &'static str {
        ARPABET[(self.0 / 4) as usize]
    }

    /// CMUdict stress: 0 unstressed, 1 primary, 2 secondary; `None` for consonants and for
    /// phones from the letter-to-sound rules.
    pub fn stress(self) -> Option<u8> {
        (self.0 % 4 != 3).then_some(self.0 % 4)
    }

    /// The same phone without its stress mark.
    pub fn unstressed(self) -> Phone {
        Phone(self.0 / 4 * 4 + 3)
    }
}

impl std::fmt::Display for Phone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.stress() {
            Some(s) => write!(f, "{}{s}", self.name()),
            None => f.write_str(self.name()),
        }
    }
}

/// Classes the frame classifier predicts: phones that look alike on the lips grouped together.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhoneGroup {
    /// Pause.
    Silence,
    /// Bilabials P B M: lips closed.
    Bilabial,
    /// Labiodentals F V.
    Labiodental,
    /// Fricatives and affricates TH DH S Z SH ZH CH JH.
    Sibilant,
    /// Alveolar stops T D.
    Alveolar,
    /// Velar stops K G and HH.
    Velar,
    /// Nasals N NG.
    Nasal,
    /// Lateral L.
    Lateral,
    /// Rhotics R ER.
    Rhotic,
    /// Rounded W UW UH.
    Rounded,
    /// Close front Y IY IH.
    CloseFront,
    /// Open vowels AA AY AW AH.
    Open,
    /// Mid front vowels AE EH EY AX.
    Mid,
    /// Back rounded vowels AO OW OY.
    Back,
}

impl PhoneGroup {
    /// All groups in index order.
    pub const ALL: [PhoneGroup; 14] = [
        PhoneGroup::Silence,
        PhoneGroup::Bilabial,
        PhoneGroup::Labiodental,
        PhoneGroup::Sibilant,
        PhoneGroup::Alveolar,
        PhoneGroup::Velar,
        PhoneGroup::Nasal,
        PhoneGroup::Lateral,
        PhoneGroup::Rhotic,
        PhoneGroup::Rounded,
        PhoneGroup::CloseFront,
        PhoneGroup::Open,
        PhoneGroup::Mid,
        PhoneGroup::Back,
    ];
    /// Number of groups.
    pub const COUNT: usize = 14;

    /// Dense index.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Probabilities all on this group.
    pub fn one_hot(self) -> [f32; PhoneGroup::COUNT] {
        let mut groups = [0.0; PhoneGroup::COUNT];
        groups[self.index()] = 1.0;
        groups
    }

    /// The ARPAbet phones of this group.
    pub fn phones(self) -> &'static [&'static str] {
        match self {
            PhoneGroup::Silence => &["sil"],
            PhoneGroup::Bilabial => &["P", "B", "M"],
            PhoneGroup::Labiodental => &["F", "V"],
            PhoneGroup::Sibilant => &["TH", "DH", "S", "Z", "SH", "ZH", "CH", "JH"],
            PhoneGroup::Alveolar => &["T", "D"],
            PhoneGroup::Velar => &["K", "G", "HH"],
            PhoneGroup::Nasal => &["N", "NG"],
            PhoneGroup::Lateral => &["L"],
            PhoneGroup::Rhotic => &["R", "ER"],
            PhoneGroup::Rounded => &["W", "UW", "UH"],
            PhoneGroup::CloseFront => &["Y", "IY", "IH"],
            PhoneGroup::Open => &["AA", "AY", "AW", "AH"],
            PhoneGroup::Mid => &["AE", "EH", "EY", "AX"],
            PhoneGroup::Back => &["AO", "OW", "OY"],
        }
    }

    /// The group of an ARPAbet phone (stress digits ignored); unknown labels (`sp`, `spn`, empty)
    /// count as silence.
    pub fn of_phone(phone: &str) -> PhoneGroup {
        let phone = phone.trim_end_matches(|c: char| c.is_ascii_digit());
        // the tap sounds like a brief R (espeak-ng says `branco`'s as an approximant): the
        // alignment hears it so, while its mouth is D's; it is not one of the group's phones,
        // whose shapes set the no-transcript decision table (English's, which never has a tap)
        if phone.eq_ignore_ascii_case("DX") {
            return PhoneGroup::Rhotic;
        }
        PhoneGroup::ALL
            .into_iter()
            .find(|g| g.phones().iter().any(|p| p.eq_ignore_ascii_case(phone)))
            .unwrap_or(PhoneGroup::Silence)
    }
}

/// Shapes Rhubarb's rules allow for a phone (before the basic-shape fallback); `None` for an
/// unknown phone. Same table as `score_cues.py`'s `ALLOWED`.
pub fn allowed_shapes(phone: &str) -> Option<&'static str> {
    const OPEN: &str = "BCDEFGH";
    Some(match phone {
        "AO" => "E",
        "AA" => "D",
        "IY" => "B",
        "UW" => "F",
        "EH" => "C",
        "IH" => "B",
        "UH" => "F",
        "AH" => "CD",
        "AE" => "C",
        "EY" => "CB",
        "AY" => "CDB",
        "OW" => "EF",
        "AW" => "CDE",
        "OY" => "EB",
        "ER" => "EBC",
        "P" | "B" | "M" => "A",
        "T" | "D" | "DX" => "BFBCDEFGH",
        "K" | "G" => OPEN,
        "CH" | "JH" => "BF",
        "F" | "V" => "G",
        "TH" | "DH" | "S" | "Z" | "SH" | "ZH" => "BF",
        "HH" => "ABCDEFGHX",
        "N" => "BCFH",
        "NG" => "BCEF",
        "L" => "BEFH",
        "R" => "BEF",
        "Y" => "BCF",
        "W" => "F",
        "sil" => "XA",
        _ => return None,
    })
}

/// The one shape a phone is drawn with (`viseme_map.tsv`'s `rhubarb_primary`); X for silence
/// and unknown phones.
pub fn primary_shape(phone: &str) -> MouthShape {
    match phone {
        "P" | "B" | "M" => MouthShape::A,
        "F" | "V" => MouthShape::G,
        "K" | "G" | "HH" | "AH" | "AX" | "AE" | "EH" | "EY" => MouthShape::C,
        "L" => MouthShape::H,
        "W" | "UH" | "UW" => MouthShape::F,
        "AA" | "AY" | "AW" => MouthShape::D,
        "AO" | "ER" | "OW" | "OY" => MouthShape::E,
        "TH" | "DH" | "T" | "D" | "DX" | "NG" | "CH" | "JH" | "SH" | "ZH" | "S" | "Z" | "N" | "R" | "Y" | "IH" | "IY" => MouthShape::B,
        _ => MouthShape::X,
    }
}

/// Jaw openness the metric assigns to a shown shape (`SHAPE_OPEN`).
pub fn shape_openness(shape: MouthShape) -> f32 {
    match shape {
        MouthShape::X | MouthShape::A => 0.0,
        MouthShape::B => 0.2,
        MouthShape::C => 0.55,
        MouthShape::D => 1.0,
        MouthShape::E => 0.5,
        MouthShape::F => 0.2,
        MouthShape::G => 0.1,
        MouthShape::H => 0.6,
    }
}

/// Jaw openness of a spoken phone (`PHONE_OPEN`, the `jaw_open` column of `viseme_map.tsv`);
/// 0.3 for unknown phones, as the metric does.
pub fn phone_openness(phone: &str) -> f32 {
    match phone {
        "AA" => 1.0,
        "AE" | "AO" => 0.8,
        "AH" => 0.7,
        "AW" | "AY" => 0.9,
        "EH" | "OY" => 0.6,
        "ER" => 0.4,
        "EY" | "OW" | "HH" => 0.5,
        "IH" | "UH" | "R" | "T" | "D" | "DX" | "N" => 0.3,
        "IY" | "UW" | "TH" | "DH" | "S" | "Z" | "Y" => 0.2,
        "P" | "B" | "M" | "sil" => 0.0,
        "F" | "V" => 0.1,
        "L" | "K" | "G" | "NG" => 0.35,
        "SH" | "ZH" | "CH" | "JH" => 0.25,
        "W" => 0.15,
        _ => 0.3,
    }
}

/// The vowels of the `vow_closed` metric.
pub fn is_vowel(phone: &str) -> bool {
    matches!(
        phone,
        "AA" | "AE" | "AH" | "AO" | "AW" | "AY" | "EH" | "ER" | "EY" | "IH" | "IY" | "OW" | "OY" | "UH" | "UW"
    )
}

/// Whether a shape shows closed lips (A or X), as the metrics define it.
pub fn is_closed(shape: MouthShape) -> bool {
    matches!(shape, MouthShape::A | MouthShape::X)
}

/// One interval of a phone alignment.
#[derive(Clone, Debug, PartialEq)]
pub struct PhoneInterval {
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
    /// ARPAbet phone without stress, `sil` for silence.
    pub phone: String,
}

/// A malformed phone alignment line.
#[derive(Debug, thiserror::Error)]
#[error("phone alignment line {line}: {detail} (expected `start<TAB>end<TAB>PHONE`)")]
pub struct PhoneParseError {
    /// 1-based line number.
    pub line: usize,
    /// What was wrong.
    pub detail: String,
}

/// Parses `start<TAB>end<TAB>PHONE` lines; lines with fewer than three fields are skipped, as
/// the reference script does.
pub fn parse_phones(text: &str) -> Result<Vec<PhoneInterval>, PhoneParseError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() < 3 {
            continue;
        }
        let number = |s: &str| {
            s.trim().parse::<f64>().map_err(|e| PhoneParseError { line: i + 1, detail: format!("{s:?}: {e}") })
        };
        out.push(PhoneInterval { start: number(fields[0])?, end: number(fields[1])?, phone: fields[2].to_string() });
    }
    Ok(out)
}

/// The phone spoken at time `t` (`sil` outside every interval).
pub fn phone_at(phones: &[PhoneInterval], t: f64) -> &str {
    phones.iter().find(|p| p.start <= t && t < p.end).map_or("sil", |p| p.phone.as_str())
}

/// Frame labels of an alignment: group index and jaw target per 10 ms frame centre.
pub fn labels_of(phones: &[PhoneInterval], frames: usize) -> (Vec<u8>, Vec<f32>) {
    (0..frames)
        .map(|i| {
            let t = (i as f64 + 0.5) * FRAME_SECONDS;
            let phone = phone_at(phones, t);
            (PhoneGroup::of_phone(phone).index() as u8, phone_openness(phone))
        })
        .unzip()
}
