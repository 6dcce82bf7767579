//! Pre-flight lint: everything wrong with a G-code file that can be known
//! before the first byte goes to the printer.

use super::command::{self, Command};
use super::frame::framed_len;
use super::state::MachineState;
use crate::error::Error;
use std::fmt;

/// Marlin's MAX_CMD_SIZE (96) includes the terminating NUL: a framed line
/// `N<n> <cmd>*<cs>` may have at most 95 bytes before its newline.
pub const MAX_FRAMED_BYTES: usize = 95;
/// Line numbers the sender may spend before the job (handshake, resume preamble).
pub const LINE_NUMBER_HEADROOM: usize = 100;
/// Moves may end this far outside the bed before the lint objects, mm.
pub const BED_TOLERANCE_MM: f64 = 0.5;
/// How many problems are listed before "and N more".
pub const MAX_LISTED_PROBLEMS: usize = 20;

pub use crate::printer::MachineLimits;

/// One line of the job as it will be sent.
#[derive(Debug, Clone, PartialEq)]
pub struct JobLine {
    /// 1-based line number in the file.
    pub file_line: usize,
    pub cmd: Command,
    /// Layer number as the file counts it (`;LAYER:n`), or the count of Z
    /// increases when the file has no layer comments; 0 before the first layer.
    pub layer: u32,
    /// Which layer this is, counting from 1 (0 before the first).
    pub layer_ordinal: u32,
    /// Estimated duration from feedrates, s.
    pub duration_s: f64,
}

impl JobLine {
    /// What goes between `N<n> ` and `*`.
    pub fn text(&self) -> String {
        self.cmd.to_string()
    }
}

/// A linted job, ready to send.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Job {
    pub lines: Vec<JobLine>,
    /// How many layers the job has.
    pub layers: u32,
}

impl Job {
    pub fn estimated_s(&self) -> f64 {
        self.lines.iter().map(|l| l.duration_s).sum()
    }

    /// Index of the first job line at or after file line `file_line`.
    pub fn index_of_file_line(&self, file_line: usize) -> Option<usize> {
        self.lines.iter().position(|l| l.file_line >= file_line)
    }

    /// Index of the first job line of layer `layer` (the file's numbering).
    pub fn index_of_layer(&self, layer: u32) -> Option<usize> {
        self.lines.iter().position(|l| l.layer == layer)
    }
}

/// A problem that stops the send.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub file_line: usize,
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.file_line, self.message)
    }
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct LintReport {
    pub job: Job,
    /// Changes made because they keep every value the firmware reads, said to the user.
    pub fixes: Vec<String>,
    pub problems: Vec<Problem>,
}

impl LintReport {
    /// The problems as one error naming the file and the lines.
    pub fn into_result(self, file: &str) -> Result<LintReport, Error> {
        if self.problems.is_empty() {
            return Ok(self);
        }
        let mut msg = format!(
            "refused before sending, {} problem(s):",
            self.problems.len()
        );
        for p in self.problems.iter().take(MAX_LISTED_PROBLEMS) {
            msg.push_str(&format!("\n  {p}"));
        }
        if self.problems.len() > MAX_LISTED_PROBLEMS {
            msg.push_str(&format!(
                "\n  … and {} more",
                self.problems.len() - MAX_LISTED_PROBLEMS
            ));
        }
        Err(Error::Parse {
            file: file.to_string(),
            message: msg,
        })
    }
}

/// Splits `raw` into the command part and the comment after `;`.
fn split_comment(raw: &str) -> (&str, Option<&str>) {
    match raw.find(';') {
        Some(i) => (&raw[..i], Some(&raw[i + 1..])),
        None => (raw, None),
    }
}

/// What a file's own framing (`N<n> … *<cs>`, as captured from a host's log) was.
enum Framing<'a> {
    None(&'a str),
    /// Line number and/or checksum removed; the checksum, if any, matched.
    Stripped(&'a str),
    /// The line's own checksum does not match its text: the file is damaged.
    BadChecksum(String),
}

fn strip_framing(body: &str) -> Framing<'_> {
    let full = body.trim();
    let mut s = full;
    let mut framed = false;
    if let Some(rest) = s.strip_prefix(['N', 'n']) {
        let digits = rest
            .find(|c: char| !(c.is_ascii_digit() || c == '-'))
            .unwrap_or(rest.len());
        if digits > 0 && rest[..digits].parse::<i64>().is_ok() {
            s = rest[digits..].trim_start();
            framed = true;
        }
    }
    if let Some(i) = s.rfind('*') {
        let cs = s[i + 1..].trim();
        if !cs.is_empty() && cs.bytes().all(|b| b.is_ascii_digit()) {
            let upto = full.len() - (s.len() - i);
            let want = super::frame::checksum(&full.as_bytes()[..upto]);
            if cs.parse::<u16>().ok() != Some(u16::from(want)) {
                return Framing::BadChecksum(command::quote(&s[i..]));
            }
            s = s[..i].trim_end();
            framed = true;
        }
    }
    if framed {
        Framing::Stripped(s)
    } else {
        Framing::None(s)
    }
}

/// A number for a message: a few decimals, never hundreds of digits.
fn show(v: f64) -> String {
    if v.abs() < 1e9 {
        command::fixed(v, 3)
    } else {
        format!("{v:.3e}")
    }
}

/// Lints G-code `text` against `limits`. Never fails: problems are collected.
///
/// What is changed (said in `fixes`): CRLF, spacing, case, number format
/// (`X10.500` → `X10.5`, `+.5` → `0.5`: the same value), a file's own line
/// numbers and checksums (removed; a checksum that does not match its line is
/// refused), and `M110` lines (removed: line numbering belongs to the sender,
/// and a job's `M110` would desynchronise it mid-print). Everything else that
/// the firmware would read differently or not at all is refused.
pub fn lint(text: &str, limits: &MachineLimits) -> LintReport {
    let mut report = LintReport::default();
    let marker = |raw: &str| {
        let (body, c) = split_comment(raw);
        c.filter(|_| body.trim().is_empty())
            .and_then(|c| Command::Comment(c.trim().to_string()).layer_marker())
    };
    let has_layer_comments = text.lines().any(|l| marker(l).is_some());
    let total_lines = text.lines().count();
    let max_n = (total_lines + LINE_NUMBER_HEADROOM) as i64;
    let mut state = MachineState::default();
    let (mut layer, mut ordinal) = (0u32, 0u32);
    let mut max_z = f64::NEG_INFINITY;
    let (mut cr, mut renumbered, mut rewritten, mut m110) = (0usize, 0usize, 0usize, 0usize);
    for (i, raw) in text.split('\n').enumerate() {
        let file_line = i + 1;
        let mut raw = raw;
        if let Some(r) = raw.strip_suffix('\r') {
            raw = r;
            cr += 1;
        }
        if let Some(n) = marker(raw) {
            layer = n.unwrap_or(layer + 1);
            ordinal += 1;
        }
        let problem = |m: String| Problem {
            file_line,
            message: m,
        };
        let body = match strip_framing(split_comment(raw).0) {
            Framing::None(b) => b,
            Framing::Stripped(b) => {
                renumbered += 1;
                b
            }
            Framing::BadChecksum(cs) => {
                report.problems.push(problem(format!(
                    "the line's own checksum `{cs}` does not match it (the file is damaged)"
                )));
                continue;
            }
        };
        let cmd = match command::parse(body) {
            Ok(Some(c)) => c,
            Ok(None) => continue,
            Err(e) => {
                report.problems.push(problem(e.to_string()));
                continue;
            }
        };
        if cmd.is('M', 110) {
            m110 += 1;
            continue;
        }
        let canonical = cmd.to_string();
        if body != canonical {
            rewritten += 1;
        }
        let len = framed_len(max_n, &canonical);
        if len > MAX_FRAMED_BYTES {
            report.problems.push(problem(format!(
                "{len} bytes with line number and checksum; Marlin takes at most {MAX_FRAMED_BYTES}"
            )));
        }
        let temp = cmd.get('S').or(cmd.get('R'));
        for (codes, what, max) in [
            ([104, 109], "hotend", limits.max_hotend_c),
            ([140, 190], "bed", limits.max_bed_c),
        ] {
            if codes.iter().any(|n| cmd.is('M', *n))
                && let Some(t) = temp.filter(|t| *t > max || *t < 0.0)
            {
                report.problems.push(problem(format!(
                    "{what} temperature {} °C outside 0..={} °C",
                    show(t),
                    show(max)
                )));
            }
        }
        let eff = state.apply(&cmd);
        if let Some(p) = eff.moved_to_mm {
            let bed = [limits.bed_x_mm, limits.bed_y_mm, limits.bed_z_mm];
            for (axis, (v, max)) in ['X', 'Y', 'Z'].iter().zip(p.iter().zip(bed)) {
                // Only the axes this line moves: the others were reported where they went.
                let outside = *v < -BED_TOLERANCE_MM || *v > max + BED_TOLERANCE_MM;
                if cmd.has(*axis) && outside {
                    report.problems.push(problem(format!(
                        "move to {axis}{} outside the bed (0..={} mm)",
                        show(*v),
                        show(max)
                    )));
                }
            }
            if !has_layer_comments && p[2] > max_z + 1e-9 {
                if max_z.is_finite() || p[2] > 0.0 {
                    layer += 1;
                    ordinal += 1;
                }
                max_z = p[2];
            }
        }
        report.job.layers = ordinal;
        report.job.lines.push(JobLine {
            file_line,
            cmd,
            layer,
            layer_ordinal: ordinal,
            duration_s: eff.duration_s,
        });
    }
    report.job.layers = ordinal;
    let fixes = [
        (cr, "CRLF line ending(s) read as LF"),
        (
            renumbered,
            "line(s) had their own line number or checksum; removed (the sender numbers every line)",
        ),
        (
            m110,
            "M110 line(s) removed (line numbering is the sender's)",
        ),
        (
            rewritten,
            "line(s) sent in canonical form (spacing, case, number format; the same values)",
        ),
    ];
    for (n, what) in fixes {
        if n > 0 {
            report.fixes.push(format!("{n} {what}"));
        }
    }
    report
}

#[cfg(test)]
mod tests;
