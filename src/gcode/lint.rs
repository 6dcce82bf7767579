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
    /// Layer this line belongs to (0 = before the first layer).
    pub layer: u32,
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
    /// Highest layer number seen.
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

    /// Index of the first job line of layer `layer`.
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
    /// Changes made because they are safe, said to the user.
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

/// Removes a line number `N<n> ` and a checksum `*<cs>` the file brought along.
fn strip_framing(body: &str) -> (&str, bool) {
    let mut s = body.trim();
    let mut framed = false;
    if let Some(rest) = s.strip_prefix(['N', 'n']) {
        let digits = rest
            .find(|c: char| !(c.is_ascii_digit() || c == '-'))
            .unwrap_or(rest.len());
        if digits > 0 {
            s = rest[digits..].trim_start();
            framed = true;
        }
    }
    if let Some(i) = s.rfind('*')
        && s[i + 1..].trim().bytes().all(|b| b.is_ascii_digit())
    {
        s = s[..i].trim_end();
        framed = true;
    }
    (s, framed)
}

/// Lints G-code `text` against `limits`. Never fails: problems are collected.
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
    let mut layer = 0u32;
    let mut max_z = f64::NEG_INFINITY;
    let (mut cr, mut renumbered, mut rewritten) = (0usize, 0usize, 0usize);
    for (i, raw) in text.split('\n').enumerate() {
        let file_line = i + 1;
        let mut raw = raw;
        if let Some(r) = raw.strip_suffix('\r') {
            raw = r;
            cr += 1;
        }
        match marker(raw) {
            Some(Some(n)) => layer = n,
            Some(None) => layer += 1,
            None => {}
        }
        let problem = |m: String| Problem {
            file_line,
            message: m,
        };
        let (body, framed) = strip_framing(split_comment(raw).0);
        let cmd = match command::parse(body) {
            Ok(Some(c)) => c,
            Ok(None) => continue,
            Err(e) => {
                report.problems.push(problem(e.to_string()));
                continue;
            }
        };
        let canonical = cmd.to_string();
        if framed {
            renumbered += 1;
        } else if raw.trim() != canonical {
            rewritten += 1;
        }
        let len = framed_len(max_n, &canonical);
        if len > MAX_FRAMED_BYTES {
            report.problems.push(problem(format!(
                "{len} bytes with line number and checksum; Marlin takes at most {MAX_FRAMED_BYTES}"
            )));
        }
        let temp = cmd.get('S').or(cmd.get('R'));
        if (cmd.is('M', 104) || cmd.is('M', 109))
            && let Some(t) = temp
            && (t > limits.max_hotend_c || t < 0.0)
        {
            report.problems.push(problem(format!(
                "hotend temperature {t} °C outside 0..={} °C",
                limits.max_hotend_c
            )));
        }
        if (cmd.is('M', 140) || cmd.is('M', 190))
            && let Some(t) = temp
            && (t > limits.max_bed_c || t < 0.0)
        {
            report.problems.push(problem(format!(
                "bed temperature {t} °C outside 0..={} °C",
                limits.max_bed_c
            )));
        }
        let eff = state.apply(&cmd);
        if let Some(p) = eff.moved_to_mm {
            let bed = [limits.bed_x_mm, limits.bed_y_mm, limits.bed_z_mm];
            for (axis, (v, max)) in ["X", "Y", "Z"].iter().zip(p.iter().zip(bed)) {
                if *v < -BED_TOLERANCE_MM || *v > max + BED_TOLERANCE_MM {
                    report.problems.push(problem(format!(
                        "move to {axis}{v} outside the bed (0..={max} mm)"
                    )));
                }
            }
            if !has_layer_comments && p[2] > max_z + 1e-9 {
                if max_z.is_finite() || p[2] > 0.0 {
                    layer += 1;
                }
                max_z = p[2];
            }
        }
        report.job.layers = report.job.layers.max(layer);
        report.job.lines.push(JobLine {
            file_line,
            cmd,
            layer,
            duration_s: eff.duration_s,
        });
    }
    if cr > 0 {
        report
            .fixes
            .push(format!("{cr} CRLF line ending(s) read as LF"));
    }
    if renumbered > 0 {
        report.fixes.push(format!(
            "{renumbered} line(s) had their own N/checksum; renumbered"
        ));
    }
    if rewritten > 0 {
        report.fixes.push(format!(
            "{rewritten} line(s) sent in canonical form (comments, spacing, case, number format)"
        ));
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clean_file_passes_with_layers() {
        let text = "; start\nG28\nM104 S205\n;LAYER:0\nG1 X10 Y10 Z0.2 F3000\n;LAYER:1\nG1 Z0.4\n";
        let r = lint(text, &MachineLimits::default());
        assert!(r.problems.is_empty(), "{:?}", r.problems);
        let layers: Vec<u32> = r.job.lines.iter().map(|l| l.layer).collect();
        assert_eq!(layers, vec![0, 0, 0, 1]);
        assert_eq!(r.job.lines[2].file_line, 5);
    }

    #[test]
    fn z_layers_without_comments() {
        let text = "G28\nG1 Z0.2\nG1 X5 E1\nG1 Z0.4\nG1 X6 E1\nG1 Z0.4 X7\n";
        let r = lint(text, &MachineLimits::default());
        let layers: Vec<u32> = r.job.lines.iter().map(|l| l.layer).collect();
        assert_eq!(layers, vec![0, 1, 1, 2, 2, 2]);
        assert_eq!(r.job.layers, 2);
    }

    #[test]
    fn problems_name_their_lines() {
        let long = format!("M117 {}", "x".repeat(115));
        let text = format!("G28\n{long}\nM104 S400\nM140 S60\nG1 X500\nG1 X1 é\nM190 S130\n");
        let r = lint(&text, &MachineLimits::default());
        let lines: Vec<usize> = r.problems.iter().map(|p| p.file_line).collect();
        assert_eq!(lines, vec![2, 3, 5, 6, 7]);
        assert!(r.problems[1].message.contains("400"));
        let err = r.into_result("x.gcode").unwrap_err().to_string();
        assert!(
            err.starts_with("x.gcode: refused before sending, 5 problem(s):"),
            "{err}"
        );
        assert!(err.contains("line 2: "));
    }

    #[test]
    fn limits_from_profile() {
        let toml = "[printer]\nname='x'\n[machine]\nmax_hotend_c = 300\nbed_x_mm = 250\n";
        let l = MachineLimits::from_profile_toml(toml, "p.toml").unwrap();
        // A misspelt limit is refused, not silently replaced by a default.
        let e = MachineLimits::from_profile_toml("[machine]\nmax_hotend = 400\n", "p.toml")
            .unwrap_err();
        assert!(e.to_string().contains("max_hotend"), "{e}");
        assert_eq!(l.max_hotend_c, 300.0);
        assert_eq!(l.bed_x_mm, 250.0);
        assert_eq!(l.max_bed_c, 110.0);
        let e =
            MachineLimits::from_profile_toml("[machine]\nmax_bed_c = -1\n", "p.toml").unwrap_err();
        assert!(e.to_string().contains("machine.max_bed_c"), "{e}");
    }
}
