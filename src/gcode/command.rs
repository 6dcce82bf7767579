//! G-code as typed commands: a pure line parser, one fixed-precision writer
//! (`Display`) and a streaming reader, in the shape of klipper_estimator's.
//!
//! ```
//! use shellprint::gcode::command::{Command, Move, parse};
//! let c = parse("g1 x10.500 Y2 F1200 ; wall").unwrap().unwrap();
//! let m = Move { x: Some(10.5), y: Some(2.0), f: Some(1200.0), ..Move::G1 };
//! assert_eq!(c, Command::Move(m));
//! assert_eq!(c.to_string(), "G1 X10.5 Y2 F1200");
//! ```
//!
//! The writer prints coordinates, feedrates and temperatures with at most
//! [`COORD_DECIMALS`] decimals and E with at most [`E_DECIMALS`], trailing
//! zeros trimmed, never an exponent, `-0` as `0`. The parser reads only the
//! number forms Marlin reads the same way everywhere (`-1`, `+.5`, `2.`):
//! exponents, hex, `nan` and `inf` are refused, never reinterpreted (Marlin's
//! own parser would read `1e9` as `1` followed by a word `E9`). A line parses
//! to a typed command only when the writer gives it back with every value
//! unchanged; otherwise it stays [`Command::Other`] with its words as written.

use std::fmt;
use std::io::BufRead;

/// Decimals written for X, Y, Z, F, temperatures and other values (mm, mm/min, °C).
pub const COORD_DECIMALS: usize = 3;
/// Decimals written for E (mm of filament).
pub const E_DECIMALS: usize = 5;
/// Longest piece of a line quoted back in an error message, characters.
pub const MAX_QUOTED_CHARS: usize = 24;
/// Longest line the reader takes, bytes. Marlin's buffer is 96 bytes; a line
/// 40 times that is not G-code, and reading it whole is not needed to say so.
pub const MAX_LINE_BYTES: usize = 4096;
/// Largest magnitude a value may have: Marlin reads 32-bit floats, whose
/// integers are exact below 2²⁴, and no machine moves or heats that far.
pub const MAX_ABS_VALUE: f64 = 1e7;

/// Commands whose argument is free text, as Marlin treats them.
const TEXT_ARG_M: &[u32] = &[23, 28, 30, 32, 117, 118, 928];

/// The command code: letter (`G`, `M`, `T`), number and optional sub-code (`G29.1`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Code {
    pub letter: char,
    pub number: u32,
    pub sub: Option<u32>,
}

impl Code {
    pub const fn new(letter: char, number: u32) -> Code {
        Code {
            letter,
            number,
            sub: None,
        }
    }

    pub fn is(&self, letter: char, number: u32) -> bool {
        self.letter == letter && self.number == number && self.sub.is_none()
    }
}

/// One parameter word of an [`Command::Other`]: a letter and its value as
/// written (`G28 X` has none), so that sending it changes nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct Word {
    pub letter: char,
    pub value: Option<String>,
}

impl Word {
    /// A word with a number, written at [`COORD_DECIMALS`].
    pub fn num(letter: char, v: f64) -> Word {
        Word {
            letter,
            value: Some(fixed(v, COORD_DECIMALS)),
        }
    }

    /// The value as a number (the text was checked when it was parsed).
    pub fn number(&self) -> Option<f64> {
        self.value.as_deref().and_then(|v| v.parse().ok())
    }
}

/// Which heater a temperature command sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Heater {
    /// M104 / M109.
    Hotend,
    /// M140 / M190.
    Bed,
    /// M141 / M191.
    Chamber,
}

/// Absolute or relative coordinates (G90/G91 for all axes, M82/M83 for E).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Positioning {
    Absolute,
    Relative,
}

/// A command that is not typed: its code and its words as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Other {
    pub code: Code,
    pub words: Vec<Word>,
    /// Free-text argument of M117/M118/M23/… kept verbatim.
    pub text: Option<String>,
}

/// G0 (travel) or G1 (print move): coordinates in mm, `f` in mm/min; a
/// coordinate left out keeps its value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    pub g: u8,
    pub x: Option<f64>,
    pub y: Option<f64>,
    pub z: Option<f64>,
    pub e: Option<f64>,
    pub f: Option<f64>,
}

impl Move {
    /// `G0` with no coordinates, for `Move { x: Some(1.0), ..Move::G0 }`.
    pub const G0: Move = Move {
        g: 0,
        x: None,
        y: None,
        z: None,
        e: None,
        f: None,
    };
    /// `G1` with no coordinates.
    pub const G1: Move = Move { g: 1, ..Move::G0 };
}

/// One G-code command.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// G0 (travel) or G1 (print move).
    Move(Move),
    /// M104/M140/M141 (`wait` false) or M109/M190/M191 (`wait` true) with `S`.
    SetTemperature {
        heater: Heater,
        target_c: f64,
        wait: bool,
    },
    /// M106: fan `index` (P, 0 is written without it) at PWM 0..=255 (S).
    Fan { index: u8, pwm: u8 },
    /// M107: fan `index` off.
    FanOff { index: u8 },
    /// G28; no axis named homes all of them.
    Home { x: bool, y: bool, z: bool },
    /// G4, written in milliseconds (`G4 P500`).
    Dwell { ms: u64 },
    /// G92: the current position is declared to be these coordinates, mm.
    SetPosition {
        x: Option<f64>,
        y: Option<f64>,
        z: Option<f64>,
        e: Option<f64>,
    },
    /// G90 / G91.
    Positioning(Positioning),
    /// M82 / M83.
    ExtrusionMode(Positioning),
    /// A whole-line comment, without its `;` (`LAYER:3`, `TYPE:WALL-OUTER`).
    Comment(String),
    /// Everything else, kept as written.
    Other(Other),
}

/// Why a line did not parse. Quoted text is cut to [`MAX_QUOTED_CHARS`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    #[error("non-ASCII character (Marlin reads bytes, not UTF-8)")]
    NonAscii,
    #[error("control character {0:#04x}")]
    Control(u8),
    #[error("`{0}` is not a G, M or T command")]
    NotACommand(String),
    #[error("`{0}` has an exponent; Marlin reads no exponents (write the number out)")]
    Exponent(String),
    #[error("`{0}` is hexadecimal; Marlin reads decimal numbers only")]
    Hex(String),
    #[error("`{0}` is not a number")]
    NotANumber(String),
    #[error("`{0}` is beyond ±{max} and cannot be meant", max = MAX_ABS_VALUE)]
    OutOfRange(String),
    #[error("unexpected `{0}`")]
    Unexpected(String),
    #[error("{0} given twice; which one the firmware takes differs")]
    Repeated(char),
    #[error("line number `{0}` inside the file (numbering is the sender's)")]
    LineNumber(String),
    #[error("checksum `{0}` inside the file (checksums are the sender's)")]
    Checksum(String),
    #[error("line longer than {MAX_LINE_BYTES} bytes")]
    TooLong,
}

/// `s` cut to [`MAX_QUOTED_CHARS`] characters, with `…` when cut.
pub fn quote(s: &str) -> String {
    let mut it = s.chars();
    let head: String = it.by_ref().take(MAX_QUOTED_CHARS).collect();
    if it.next().is_some() {
        format!("{head}…")
    } else {
        head
    }
}

/// `v` with at most `decimals` decimals, trailing zeros trimmed, `-0` as `0`,
/// never an exponent.
pub fn fixed(v: f64, decimals: usize) -> String {
    let mut out = String::with_capacity(24);
    // Writing to a String cannot fail.
    let _ = write_fixed(&mut out, v, decimals);
    out
}

/// [`fixed`] written straight into `w` (no text allocated on the way).
pub fn write_fixed<W: fmt::Write + ?Sized>(w: &mut W, v: f64, decimals: usize) -> fmt::Result {
    match fixed_by_integers(v, decimals) {
        Some(Scaled {
            negative,
            int,
            frac,
            digits,
        }) => {
            if negative {
                w.write_char('-')?;
            }
            w.write_str(itoa::Buffer::new().format(int))?;
            if digits > 0 {
                w.write_char('.')?;
                let mut buf = itoa::Buffer::new();
                let f = buf.format(frac);
                for _ in f.len()..digits {
                    w.write_char('0')?;
                }
                w.write_str(f)?;
            }
            Ok(())
        }
        None => w.write_str(&fixed_by_format(v, decimals)),
    }
}

/// Powers of ten an f64 holds exactly.
const POW10: [u64; 10] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
    1_000_000_000,
];
/// Largest scaled value v·10^decimals the integer path takes (far below
/// 2⁵³, where every integer is exact).
const FAST_FIXED_MAX: f64 = 1e12;
/// How close to a rounding tie the scaled value may be before the exact
/// decimal expansion (the standard formatter) has to decide: an absolute
/// part, and a relative part ten times the error of one multiplication
/// (2⁻⁵³ ≈ 1.1·10⁻¹⁶ of the product).
const TIE_MARGIN: f64 = 1e-6;
const TIE_MARGIN_REL: f64 = 1e-15;

/// A value rounded to some decimals: sign, integer part, and the
/// fraction's significant digits (trailing zeros dropped).
struct Scaled {
    negative: bool,
    int: u64,
    frac: u64,
    digits: usize,
}

/// The same number as [`fixed_by_format`] writes, by integer arithmetic on
/// the rounded, scaled value: the standard formatter's exact expansion is
/// slow and G-code writes millions of numbers. `None` where that could
/// round differently (near a tie, large values, many decimals).
fn fixed_by_integers(v: f64, decimals: usize) -> Option<Scaled> {
    if decimals >= POW10.len() || !v.is_finite() {
        return None;
    }
    let scale = POW10[decimals];
    let x = v * scale as f64;
    if x.abs() >= FAST_FIXED_MAX
        || (x - x.floor() - 0.5).abs() < TIE_MARGIN + TIE_MARGIN_REL * x.abs()
    {
        return None;
    }
    let n = x.round() as i64;
    let a = n.unsigned_abs();
    let (int, mut frac) = (a / scale, a % scale);
    let mut digits = decimals;
    while digits > 0 && frac % 10 == 0 {
        frac /= 10;
        digits -= 1;
    }
    // Zero has no sign (`-0` is written `0`).
    Some(Scaled {
        negative: n < 0,
        int,
        frac,
        digits,
    })
}

fn fixed_by_format(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    let t = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s.as_str()
    };
    if t == "-0" { "0".into() } else { t.into() }
}

/// Reads a number the way every firmware reads it: `[+-]digits[.digits]`.
fn plain_number(t: &str) -> bool {
    let body = t.strip_prefix(['+', '-']).unwrap_or(t);
    let (int, frac) = body.split_once('.').unwrap_or((body, ""));
    (!int.is_empty() || !frac.is_empty())
        && int.bytes().all(|b| b.is_ascii_digit())
        && frac.bytes().all(|b| b.is_ascii_digit())
}

fn parse_words(rest: &str) -> Result<Vec<Word>, ParseError> {
    let b = rest.as_bytes();
    let mut words: Vec<Word> = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b' ' || c == b'\t' {
            i += 1;
            continue;
        }
        let token_end = rest[i..].find([' ', '\t']).map_or(b.len(), |k| i + k);
        let token = &rest[i..token_end];
        if !c.is_ascii_alphabetic() {
            return Err(ParseError::Unexpected(quote(token)));
        }
        let start = i + 1;
        let mut j = start;
        while j < b.len() && matches!(b[j], b'0'..=b'9' | b'+' | b'-' | b'.') {
            j += 1;
        }
        let value = &rest[start..j];
        if j < b.len() && b[j].is_ascii_alphabetic() {
            let next = b[j];
            let after = b.get(j + 1).copied();
            let has_digit = value.bytes().any(|d| d.is_ascii_digit());
            let unsigned = value.trim_start_matches(['+', '-']);
            let lower_rest = rest[j..token_end].to_ascii_lowercase();
            if has_digit
                && matches!(next, b'e' | b'E')
                && after.is_some_and(|a| matches!(a, b'0'..=b'9' | b'+' | b'-' | b'.'))
            {
                return Err(ParseError::Exponent(quote(token)));
            }
            if unsigned == "0" && matches!(next, b'x' | b'X') {
                return Err(ParseError::Hex(quote(token)));
            }
            if unsigned.is_empty()
                && (lower_rest.starts_with("nan") || lower_rest.starts_with("inf"))
            {
                return Err(ParseError::NotANumber(quote(token)));
            }
        } else if j < b.len() && b[j] != b' ' && b[j] != b'\t' {
            return Err(ParseError::Unexpected(quote(token)));
        }
        let letter = (c as char).to_ascii_uppercase();
        let value = if value.is_empty() {
            None
        } else {
            if !plain_number(value) {
                return Err(ParseError::NotANumber(quote(&rest[i..j])));
            }
            let v: f64 = value
                .parse()
                .map_err(|_| ParseError::NotANumber(quote(&rest[i..j])))?;
            if v.abs() > MAX_ABS_VALUE {
                return Err(ParseError::OutOfRange(quote(&rest[i..j])));
            }
            Some(value.to_string())
        };
        if words.iter().any(|w| w.letter == letter) {
            return Err(ParseError::Repeated(letter));
        }
        words.push(Word { letter, value });
        i = j;
    }
    Ok(words)
}

/// Parses one line (without its newline). `Ok(None)` for a blank line; a
/// comment-only line is [`Command::Comment`]; a comment after a command is
/// dropped (it is not sent). A line number (`N12 …`) or checksum (`…*27`) is
/// an error: framing belongs to the sender ([`crate::gcode::lint`] strips it).
pub fn parse(raw: &str) -> Result<Option<Command>, ParseError> {
    let raw = raw.strip_suffix('\r').unwrap_or(raw);
    let (body, comment) = match raw.find(';') {
        Some(k) => (&raw[..k], Some(&raw[k + 1..])),
        None => (raw, None),
    };
    let s = body.trim_matches([' ', '\t']);
    if s.is_empty() {
        return Ok(comment.map(|c| Command::Comment(c.trim().to_string())));
    }
    if !s.is_ascii() {
        return Err(ParseError::NonAscii);
    }
    if let Some(c) = s.bytes().find(|b| b.is_ascii_control() && *b != b'\t') {
        return Err(ParseError::Control(c));
    }
    let first = s.as_bytes()[0].to_ascii_uppercase();
    if first == b'N' && s[1..].starts_with(|c: char| c.is_ascii_digit() || c == '-') {
        let end = s.find([' ', '\t']).unwrap_or(s.len());
        return Err(ParseError::LineNumber(quote(&s[..end])));
    }
    if let Some(k) = s.rfind('*') {
        return Err(ParseError::Checksum(quote(&s[k..])));
    }
    if !matches!(first, b'G' | b'M' | b'T') {
        return Err(ParseError::NotACommand(quote(s)));
    }
    let end = s[1..]
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .map_or(s.len(), |k| k + 1);
    let num_text = &s[1..end];
    let not_a_command = || ParseError::NotACommand(quote(s));
    let (number, sub) = match num_text.split_once('.') {
        Some((a, b)) => (
            a.parse().ok(),
            Some(b.parse().map_err(|_| not_a_command())?),
        ),
        None => (num_text.parse().ok(), None),
    };
    let code = Code {
        letter: first as char,
        number: number.ok_or_else(not_a_command)?,
        sub,
    };
    let rest = &s[end..];
    if code.letter == 'M' && sub.is_none() && TEXT_ARG_M.contains(&code.number) {
        let t = rest.trim();
        return Ok(Some(Command::Other(Other {
            code,
            words: Vec::new(),
            text: (!t.is_empty()).then(|| t.to_string()),
        })));
    }
    if !rest.is_empty()
        && !rest.starts_with([' ', '\t'])
        && !rest.starts_with(|c: char| c.is_ascii_alphabetic())
    {
        return Err(ParseError::Unexpected(quote(rest)));
    }
    let other = Other {
        code,
        words: parse_words(rest)?,
        text: None,
    };
    Ok(Some(typed(&other).unwrap_or(Command::Other(other))))
}

/// The typed form of `o`, when there is one that writes every value back unchanged.
fn typed(o: &Other) -> Option<Command> {
    let c = o.code;
    let only = |allowed: &str| o.words.iter().all(|w| allowed.contains(w.letter));
    let all_valued = o.words.iter().all(|w| w.value.is_some());
    let get = |l: char| {
        o.words
            .iter()
            .find(|w| w.letter == l)
            .and_then(Word::number)
    };
    let cmd = if (c.is('G', 0) || c.is('G', 1)) && only("XYZEF") && all_valued {
        Command::Move(Move {
            g: c.number as u8,
            x: get('X'),
            y: get('Y'),
            z: get('Z'),
            e: get('E'),
            f: get('F'),
        })
    } else if o.words.is_empty() {
        match () {
            _ if c.is('G', 90) => Command::Positioning(Positioning::Absolute),
            _ if c.is('G', 91) => Command::Positioning(Positioning::Relative),
            _ if c.is('M', 82) => Command::ExtrusionMode(Positioning::Absolute),
            _ if c.is('M', 83) => Command::ExtrusionMode(Positioning::Relative),
            _ if c.is('G', 28) => Command::Home {
                x: false,
                y: false,
                z: false,
            },
            _ if c.is('M', 107) => Command::FanOff { index: 0 },
            _ => return None,
        }
    } else if c.is('G', 28) && only("XYZ") {
        // G28 reads whether an axis is named, not its value.
        return Some(Command::Home {
            x: o.words.iter().any(|w| w.letter == 'X'),
            y: o.words.iter().any(|w| w.letter == 'Y'),
            z: o.words.iter().any(|w| w.letter == 'Z'),
        });
    } else if c.is('G', 92) && only("XYZE") && all_valued {
        Command::SetPosition {
            x: get('X'),
            y: get('Y'),
            z: get('Z'),
            e: get('E'),
        }
    } else if c.letter == 'M' && c.sub.is_none() && only("S") && all_valued && o.words.len() == 1 {
        let (heater, wait) = match c.number {
            104 => (Heater::Hotend, false),
            109 => (Heater::Hotend, true),
            140 => (Heater::Bed, false),
            190 => (Heater::Bed, true),
            141 => (Heater::Chamber, false),
            191 => (Heater::Chamber, true),
            106 => return fan(0.0, o),
            _ => return None,
        };
        Command::SetTemperature {
            heater,
            target_c: get('S')?,
            wait,
        }
    } else if c.is('M', 106) && only("PS") && all_valued && o.words.len() == 2 {
        return fan(get('P')?, o);
    } else if c.is('M', 107) && only("P") && all_valued {
        let p = get('P')?;
        let index = u8::try_from(p as i64).ok().filter(|i| f64::from(*i) == p)?;
        Command::FanOff { index }
    } else if c.is('G', 4) && o.words.len() == 1 && all_valued {
        // Milliseconds exactly, or no typed form.
        let w = &o.words[0];
        let v = w.number()?;
        let ms = match w.letter {
            'P' => v,
            'S' => (v * 1000.0).round(),
            _ => return None,
        };
        // In range as milliseconds too: `G4 S114105` would print as a P
        // beyond what the parser reads back (found by fuzzing).
        let exact = (0.0..=MAX_ABS_VALUE).contains(&ms)
            && ms.fract() == 0.0
            && (w.letter == 'P' || ms / 1000.0 == v);
        return exact.then_some(Command::Dwell { ms: ms as u64 });
    } else {
        return None;
    };
    // Only when the writer keeps every value the firmware reads.
    let back = cmd.to_string();
    let again = parse_words(back.split_once(' ').map_or("", |x| x.1)).ok()?;
    let same = o.words.len() == again.len()
        && o.words.iter().all(|w| {
            again
                .iter()
                .any(|a| a.letter == w.letter && a.number() == w.number())
        });
    same.then_some(cmd)
}

fn fan(p: f64, o: &Other) -> Option<Command> {
    let byte = |v: f64| u8::try_from(v as i64).ok().filter(|b| f64::from(*b) == v);
    let s = o.words.iter().find(|w| w.letter == 'S')?.number()?;
    Some(Command::Fan {
        index: byte(p)?,
        pwm: byte(s)?,
    })
}

impl Command {
    /// A fan at a fraction 0..=1 of full speed (clamped), as PWM 0..=255.
    pub fn fan_fraction(index: u8, fraction: f64) -> Command {
        let pwm = (fraction.clamp(0.0, 1.0) * 255.0).round() as u8;
        Command::Fan { index, pwm }
    }

    /// The command code (`None` for a comment).
    pub fn code(&self) -> Option<Code> {
        let c = |l, n| Some(Code::new(l, n));
        match self {
            Command::Move(m) => c('G', u32::from(m.g)),
            Command::SetTemperature { heater, wait, .. } => {
                let base = match heater {
                    Heater::Hotend => 104,
                    Heater::Bed => 140,
                    Heater::Chamber => 141,
                };
                let n = match (heater, wait) {
                    (Heater::Hotend, true) => 109,
                    (_, true) => base + 50,
                    (_, false) => base,
                };
                c('M', n)
            }
            Command::Fan { .. } => c('M', 106),
            Command::FanOff { .. } => c('M', 107),
            Command::Home { .. } => c('G', 28),
            Command::Dwell { .. } => c('G', 4),
            Command::SetPosition { .. } => c('G', 92),
            Command::Positioning(Positioning::Absolute) => c('G', 90),
            Command::Positioning(Positioning::Relative) => c('G', 91),
            Command::ExtrusionMode(Positioning::Absolute) => c('M', 82),
            Command::ExtrusionMode(Positioning::Relative) => c('M', 83),
            Command::Comment(_) => None,
            Command::Other(o) => Some(o.code),
        }
    }

    /// Whether the command is `letter``number` (no sub-code).
    pub fn is(&self, letter: char, number: u32) -> bool {
        self.code().is_some_and(|c| c.is(letter, number))
    }

    /// The value of word `letter`, whatever the variant (`G4` reads as `P` ms).
    pub fn get(&self, letter: char) -> Option<f64> {
        match self {
            Command::Move(m) => match letter {
                'X' => m.x,
                'Y' => m.y,
                'Z' => m.z,
                'E' => m.e,
                'F' => m.f,
                _ => None,
            },
            Command::SetPosition { x, y, z, e } => match letter {
                'X' => *x,
                'Y' => *y,
                'Z' => *z,
                'E' => *e,
                _ => None,
            },
            Command::SetTemperature { target_c, .. } => (letter == 'S').then_some(*target_c),
            Command::Fan { index, pwm } => match letter {
                'S' => Some(f64::from(*pwm)),
                'P' => Some(f64::from(*index)),
                _ => None,
            },
            Command::FanOff { index } => (letter == 'P').then_some(f64::from(*index)),
            Command::Dwell { ms } => (letter == 'P').then_some(*ms as f64),
            Command::Other(o) => o
                .words
                .iter()
                .find(|w| w.letter == letter)
                .and_then(Word::number),
            _ => None,
        }
    }

    /// Whether word `letter` is present (with or without a value).
    pub fn has(&self, letter: char) -> bool {
        match self {
            Command::Home { x, y, z } => match letter {
                'X' => *x,
                'Y' => *y,
                'Z' => *z,
                _ => false,
            },
            Command::Other(o) => o.words.iter().any(|w| w.letter == letter),
            _ => self.get(letter).is_some(),
        }
    }

    /// G0–G3, typed or not.
    pub fn is_move(&self) -> bool {
        self.code()
            .is_some_and(|c| c.letter == 'G' && c.sub.is_none() && c.number <= 3)
    }

    /// `n` of a `LAYER:n` comment, or `Some(None)` for `LAYER_CHANGE`.
    pub fn layer_marker(&self) -> Option<Option<u32>> {
        let Command::Comment(c) = self else {
            return None;
        };
        if let Some(n) = c.strip_prefix("LAYER:") {
            return n.trim().parse().ok().map(Some);
        }
        (c == "LAYER_CHANGE").then_some(None)
    }

    /// Every value finite and within [`MAX_ABS_VALUE`] (the writer prints
    /// whatever it is given; a NaN written as `NaN` is refused by every reader here).
    pub fn validate(&self) -> Result<(), ParseError> {
        for l in ['X', 'Y', 'Z', 'E', 'F', 'S'] {
            if let Some(v) = self.get(l) {
                if !v.is_finite() {
                    return Err(ParseError::NotANumber(format!("{l}{v}")));
                }
                if v.abs() > MAX_ABS_VALUE {
                    return Err(ParseError::OutOfRange(format!("{l}{}", fixed(v, 0))));
                }
            }
        }
        Ok(())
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

fn axis(f: &mut fmt::Formatter<'_>, letter: char, v: Option<f64>, decimals: usize) -> fmt::Result {
    match v {
        Some(v) => {
            write!(f, " {letter}")?;
            write_fixed(f, v, decimals)
        }
        None => Ok(()),
    }
}

impl fmt::Display for Command {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const C: usize = COORD_DECIMALS;
        if let Some(code) = self.code() {
            write!(f, "{code}")?;
        }
        match self {
            Command::Move(m) => {
                axis(f, 'X', m.x, C)?;
                axis(f, 'Y', m.y, C)?;
                axis(f, 'Z', m.z, C)?;
                axis(f, 'E', m.e, E_DECIMALS)?;
                axis(f, 'F', m.f, C)
            }
            Command::SetPosition { x, y, z, e } => {
                axis(f, 'X', *x, C)?;
                axis(f, 'Y', *y, C)?;
                axis(f, 'Z', *z, C)?;
                axis(f, 'E', *e, E_DECIMALS)
            }
            Command::SetTemperature { target_c, .. } => axis(f, 'S', Some(*target_c), C),
            Command::Fan { index, pwm } => {
                if *index != 0 {
                    write!(f, " P{index}")?;
                }
                write!(f, " S{pwm}")
            }
            Command::FanOff { index } if *index != 0 => write!(f, " P{index}"),
            Command::Home { x, y, z } => {
                for (on, l) in [(x, 'X'), (y, 'Y'), (z, 'Z')] {
                    if *on {
                        write!(f, " {l}")?;
                    }
                }
                Ok(())
            }
            Command::Dwell { ms } => write!(f, " P{ms}"),
            Command::Comment(c) => write!(f, ";{c}"),
            Command::Other(o) => {
                for w in &o.words {
                    write!(f, " {}{}", w.letter, w.value.as_deref().unwrap_or(""))?;
                }
                if let Some(t) = &o.text {
                    write!(f, " {t}")?;
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

/// A command and the 1-based line it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub number: usize,
    pub command: Command,
}

/// Why the reader stopped or skipped a line.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("line {line}: {error}")]
    Parse { line: usize, error: ParseError },
    #[error("after line {line}")]
    Io {
        line: usize,
        #[source]
        source: std::io::Error,
    },
}

/// A streaming reader: an iterator of parsed lines (blank lines skipped), each
/// an `Ok` or the error of that line; reading goes on after a parse error and
/// stops after an I/O error. Lines longer than [`MAX_LINE_BYTES`] are refused
/// without being held in memory.
pub struct Reader<R> {
    inner: R,
    line: usize,
    buf: Vec<u8>,
    failed: bool,
}

impl<R: BufRead> Reader<R> {
    pub fn new(inner: R) -> Reader<R> {
        Reader {
            inner,
            line: 0,
            buf: Vec::new(),
            failed: false,
        }
    }

    /// Reads one line into `buf`; `Ok(false)` at the end, `Ok(true)` with an
    /// empty `buf` and `too_long` for an over-long line.
    fn read_line(&mut self, too_long: &mut bool) -> std::io::Result<bool> {
        self.buf.clear();
        *too_long = false;
        let mut any = false;
        loop {
            let chunk = match self.inner.fill_buf() {
                Ok(c) => c,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if chunk.is_empty() {
                return Ok(any);
            }
            any = true;
            let (part, done) = match chunk.iter().position(|&b| b == b'\n') {
                Some(k) => (&chunk[..k], Some(k + 1)),
                None => (chunk, None),
            };
            if !*too_long && self.buf.len() + part.len() <= MAX_LINE_BYTES {
                self.buf.extend_from_slice(part);
            } else {
                *too_long = true;
                self.buf.clear();
            }
            let used = done.unwrap_or(chunk.len());
            self.inner.consume(used);
            if done.is_some() {
                return Ok(true);
            }
        }
    }
}

impl<R: BufRead> Iterator for Reader<R> {
    type Item = Result<Line, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        while !self.failed {
            let mut too_long = false;
            match self.read_line(&mut too_long) {
                Ok(false) => return None,
                Ok(true) => {}
                Err(source) => {
                    self.failed = true;
                    return Some(Err(ReadError::Io {
                        line: self.line,
                        source,
                    }));
                }
            }
            self.line += 1;
            let line = self.line;
            let err = |error| Some(Err(ReadError::Parse { line, error }));
            if too_long {
                return err(ParseError::TooLong);
            }
            let Ok(text) = std::str::from_utf8(&self.buf) else {
                return err(ParseError::NonAscii);
            };
            match parse(text) {
                Ok(Some(command)) => {
                    return Some(Ok(Line {
                        number: line,
                        command,
                    }));
                }
                Ok(None) => continue,
                Err(error) => return err(error),
            }
        }
        None
    }
}

#[cfg(test)]
mod tests;
