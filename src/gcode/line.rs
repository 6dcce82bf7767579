//! A typed G-code line: a pure parser and a canonical `Display`.
//!
//! `G1 X10.500 y2 ; comment` parses to code `G1` with words `X10.5 Y2` and
//! prints back as `G1 X10.5 Y2`. Commands whose argument is free text
//! (`M117 Hello`) keep that text verbatim.

use std::fmt;

/// The command code: letter (`G`, `M`, `T`), number and optional sub-code (`G29.1`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Code {
    pub letter: char,
    pub number: u32,
    pub sub: Option<u32>,
}

impl Code {
    pub fn is(&self, letter: char, number: u32) -> bool {
        self.letter == letter && self.number == number && self.sub.is_none()
    }
}

/// One parameter word: a letter and an optional value (`G28 X` has none).
#[derive(Debug, Clone, PartialEq)]
pub struct Word {
    pub letter: char,
    pub value: Option<f64>,
}

/// A parsed command.
#[derive(Debug, Clone, PartialEq)]
pub struct GcodeLine {
    pub code: Code,
    pub words: Vec<Word>,
    /// Free-text argument of M117/M118/M23/… kept verbatim.
    pub text: Option<String>,
}

/// Why a line did not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    #[error("non-ASCII byte in `{0}`")]
    NonAscii(String),
    #[error("control character {0:#04x}")]
    Control(u8),
    #[error("`{0}` is not a G, M or T command")]
    NotACommand(String),
    #[error("bad number in word `{0}`")]
    BadNumber(String),
}

/// Commands whose argument is free text, as Marlin treats them.
const TEXT_ARG_M: &[u32] = &[23, 28, 30, 32, 117, 118, 928];

impl GcodeLine {
    pub fn get(&self, letter: char) -> Option<f64> {
        self.words
            .iter()
            .find(|w| w.letter == letter)
            .and_then(|w| w.value)
    }

    pub fn has(&self, letter: char) -> bool {
        self.words.iter().any(|w| w.letter == letter)
    }

    pub fn is_move(&self) -> bool {
        self.code.letter == 'G' && self.code.sub.is_none() && (0..=3).contains(&self.code.number)
    }
}

/// Removes a `;` comment and surrounding whitespace.
pub fn strip_comment(raw: &str) -> &str {
    match raw.find(';') {
        Some(i) => raw[..i].trim(),
        None => raw.trim(),
    }
}

/// Parses one line of G-code text (comment already stripped or not).
/// `Ok(None)` for an empty line. Existing `N<n>` prefixes and `*<cs>`
/// suffixes are dropped (the sender renumbers).
pub fn parse(raw: &str) -> Result<Option<GcodeLine>, ParseError> {
    let s = strip_comment(raw);
    if !s.is_ascii() {
        return Err(ParseError::NonAscii(s.to_string()));
    }
    if let Some(c) = s.bytes().find(|b| b.is_ascii_control() && *b != b'\t') {
        return Err(ParseError::Control(c));
    }
    let mut s = s;
    // Drop an existing line number and checksum.
    if let Some(rest) = s.strip_prefix(['N', 'n']) {
        let digits = rest
            .find(|c: char| !(c.is_ascii_digit() || c == '-'))
            .unwrap_or(rest.len());
        if digits > 0 {
            s = rest[digits..].trim_start();
        }
    }
    if let Some(i) = s.rfind('*')
        && s[i + 1..].trim().bytes().all(|b| b.is_ascii_digit())
    {
        s = s[..i].trim_end();
    }
    if s.is_empty() {
        return Ok(None);
    }
    let bytes = s.as_bytes();
    let letter = (bytes[0] as char).to_ascii_uppercase();
    if !matches!(letter, 'G' | 'M' | 'T') {
        return Err(ParseError::NotACommand(s.to_string()));
    }
    let end = s[1..]
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .map_or(s.len(), |i| i + 1);
    let num_text = &s[1..end];
    let (number, sub) = match num_text.split_once('.') {
        Some((a, b)) => (a.parse().ok(), b.parse().ok()),
        None => (num_text.parse().ok(), None),
    };
    let number: u32 = number.ok_or_else(|| ParseError::NotACommand(s.to_string()))?;
    let code = Code {
        letter,
        number,
        sub,
    };
    let rest = &s[end..];
    if letter == 'M' && sub.is_none() && TEXT_ARG_M.contains(&number) {
        let t = rest.trim();
        return Ok(Some(GcodeLine {
            code,
            words: Vec::new(),
            text: (!t.is_empty()).then(|| t.to_string()),
        }));
    }
    let mut words = Vec::new();
    let rb = rest.as_bytes();
    let mut i = 0;
    while i < rb.len() {
        let c = rb[i] as char;
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if !c.is_ascii_alphabetic() {
            return Err(ParseError::BadNumber(rest[i..].trim().to_string()));
        }
        let start = i + 1;
        let mut j = start;
        while j < rb.len()
            && !(rb[j] as char).is_ascii_alphabetic()
            && !(rb[j] as char).is_whitespace()
        {
            j += 1;
        }
        let text = &rest[start..j];
        let value = if text.is_empty() {
            None
        } else {
            let v: f64 = text
                .parse()
                .map_err(|_| ParseError::BadNumber(rest[i..j].to_string()))?;
            if !v.is_finite() {
                return Err(ParseError::BadNumber(rest[i..j].to_string()));
            }
            Some(v)
        };
        words.push(Word {
            letter: c.to_ascii_uppercase(),
            value,
        });
        i = j;
    }
    Ok(Some(GcodeLine {
        code,
        words,
        text: None,
    }))
}

/// Writes a number the shortest way that reads back to the same value.
fn write_num(f: &mut fmt::Formatter<'_>, v: f64) -> fmt::Result {
    if v == 0.0 {
        write!(f, "0")
    } else {
        write!(f, "{v}")
    }
}

impl fmt::Display for Code {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.letter, self.number)?;
        if let Some(s) = self.sub {
            write!(f, ".{s}")?;
        }
        Ok(())
    }
}

impl fmt::Display for GcodeLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.code)?;
        for w in &self.words {
            write!(f, " {}", w.letter)?;
            if let Some(v) = w.value {
                write_num(f, v)?;
            }
        }
        if let Some(t) = &self.text {
            write!(f, " {t}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn canon(s: &str) -> String {
        parse(s).unwrap().unwrap().to_string()
    }

    #[test]
    fn canonical_text() {
        assert_eq!(canon("G1 X10.500 y2.0 F1200 ; move"), "G1 X10.5 Y2 F1200");
        assert_eq!(canon("g28 x y"), "G28 X Y");
        assert_eq!(canon("N12 G1 X1 Y-11 Z2 F12000*27"), "G1 X1 Y-11 Z2 F12000");
        assert_eq!(canon("M117 Printing  shell; c"), "M117 Printing  shell");
        assert_eq!(canon("G29.1"), "G29.1");
        assert_eq!(canon("G1 X-0.0 E+.5"), "G1 X0 E0.5");
        assert_eq!(canon("G1X1Y2"), "G1 X1 Y2");
    }

    #[test]
    fn empty_and_bad_lines() {
        assert_eq!(parse("   ; only a comment"), Ok(None));
        assert_eq!(parse(""), Ok(None));
        assert!(matches!(parse("G1 X1é"), Err(ParseError::NonAscii(_))));
        assert_eq!(parse("G1 X1\x07"), Err(ParseError::Control(7)));
        assert!(matches!(parse("hello"), Err(ParseError::NotACommand(_))));
        assert!(matches!(parse("G1 X1..2"), Err(ParseError::BadNumber(_))));
    }

    #[test]
    fn accessors() {
        let l = parse("M109 S205 T0").unwrap().unwrap();
        assert!(l.code.is('M', 109));
        assert_eq!(l.get('S'), Some(205.0));
        assert!(l.has('T') && !l.has('R'));
        assert!(parse("G0 X1").unwrap().unwrap().is_move());
    }
}

#[cfg(test)]
mod props {
    use super::*;
    use proptest::prelude::*;

    fn arb_line() -> impl Strategy<Value = GcodeLine> {
        let code = (
            prop_oneof![Just('G'), Just('M'), Just('T')],
            0u32..1000,
            proptest::option::of(0u32..10),
        )
            .prop_filter("free-text commands", |(l, n, s)| {
                !(*l == 'M' && s.is_none() && TEXT_ARG_M.contains(n))
            })
            .prop_map(|(letter, number, sub)| Code {
                letter,
                number,
                sub,
            });
        let word = (
            proptest::sample::select(vec!['X', 'Y', 'Z', 'E', 'F', 'S', 'P', 'R', 'I', 'J']),
            proptest::option::of(prop_oneof![
                -1e6f64..1e6,
                (-100_000i64..100_000).prop_map(|v| v as f64 / 1000.0)
            ]),
        )
            .prop_map(|(letter, value)| Word { letter, value });
        (code, proptest::collection::vec(word, 0..6)).prop_map(|(code, words)| GcodeLine {
            code,
            words,
            text: None,
        })
    }

    proptest! {
        #[test]
        fn display_then_parse_is_identity(l in arb_line()) {
            let text = l.to_string();
            prop_assert_eq!(parse(&text), Ok(Some(l)));
        }

        #[test]
        fn any_single_byte_change_breaks_the_checksum(
            n in 0i64..1_000_000,
            cmd in "[ -)+-~]{1,60}",
            pos in 0usize..1000,
            byte in 0x20u8..0x7f,
        ) {
            let cmd = cmd.trim();
            prop_assume!(!cmd.is_empty());
            let framed = crate::gcode::frame::frame(n, cmd);
            prop_assert_eq!(crate::gcode::frame::unframe(&framed), Some((n, cmd)));
            let mut bytes = framed.clone().into_bytes();
            let i = pos % bytes.len();
            prop_assume!(bytes[i] != byte);
            bytes[i] = byte;
            let changed = String::from_utf8(bytes).unwrap();
            prop_assert_ne!(crate::gcode::frame::unframe(&changed), Some((n, cmd)));
        }
    }
}
