//! `shellprint send`: streams a linted job to a Marlin printer over serial.
//!
//! [`protocol::Protocol`] is the state machine (no I/O, unit-tested);
//! [`session::run_session`] drives it over a serial port or pseudo-terminal;
//! [`job_stream`] turns a linted [`Job`] (and a resume point) into the
//! numbered stream.

pub mod protocol;
pub mod session;

pub use protocol::{Event, Origin, Outcome, Protocol, ProtocolOptions, Stats, Temps, Timeouts};
pub use session::{Control, SendError, list_ports, open_port, run_session};

use crate::gcode::lint::{Job, MachineLimits};
use crate::gcode::resume;

/// Lift before parking on cancel, mm.
pub const CANCEL_LIFT_MM: f64 = 10.0;
/// Resend ratio above which the end report gives advice.
pub const ADVICE_RESEND_RATIO: f64 = 0.05;

/// The stream to send: the job from line index `from` (0 = the whole job),
/// preceded by the resume preamble when resuming.
pub fn job_stream(job: &Job, from: usize) -> Vec<(String, Origin)> {
    let mut out = Vec::new();
    if from > 0 {
        out.extend(
            resume::preamble(job, from)
                .into_iter()
                .map(|t| (t, Origin::Extra)),
        );
    }
    out.extend(
        job.lines
            .iter()
            .enumerate()
            .skip(from)
            .map(|(i, l)| (l.text.clone(), Origin::Job(i))),
    );
    out
}

/// What a cancel sends: heaters off, fan off, lift, park at the front, motors off.
pub fn cancel_sequence(limits: &MachineLimits) -> Vec<String> {
    vec![
        "M104 S0".into(),
        "M140 S0".into(),
        "M107".into(),
        "G91".into(),
        format!("G1 Z{CANCEL_LIFT_MM} F600"),
        "G90".into(),
        format!("G1 X0 Y{} F3000", limits.bed_y_mm),
        "M84".into(),
    ]
}

/// The end-of-job report.
pub fn report(stats: &Stats, elapsed_s: f64) -> String {
    let mut s = format!(
        "lines sent {}, resent {} (resend ratio {:.2}%), resend requests {} ({} collapsed, {} implausible), \
         timeouts {}, bytes {}, {:.1} s",
        stats.lines_sent,
        stats.lines_resent,
        100.0 * stats.resend_ratio(),
        stats.resend_requests,
        stats.resends_collapsed,
        stats.resends_implausible,
        stats.timeouts,
        stats.bytes_sent,
        elapsed_s
    );
    if stats.resend_ratio() > ADVICE_RESEND_RATIO {
        s.push_str(
            "\nadvice: many lines had to be resent; the link is noisy. Try a lower baud rate \
             (e.g. --baud 115200 instead of 250000), a shorter or shielded USB cable, or a powered hub.",
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcode::lint::lint;

    #[test]
    fn job_stream_resumes_with_a_preamble() {
        let text =
            "M104 S200\nG28\n;LAYER:1\nG1 Z0.2 F600\nG1 X5 E1\n;LAYER:2\nG1 Z0.4\nG1 X6 E1\n";
        let job = lint(text, &MachineLimits::default()).job;
        let whole = job_stream(&job, 0);
        assert_eq!(whole.len(), 6);
        assert_eq!(whole[0], ("M104 S200".to_string(), Origin::Job(0)));
        let from = job.index_of_layer(2).unwrap();
        assert_eq!(from, 4);
        let s = job_stream(&job, from);
        let pre = resume::preamble(&job, from);
        assert_eq!(s.len(), pre.len() + 2);
        assert!(s[..pre.len()].iter().all(|(_, o)| *o == Origin::Extra));
        assert_eq!(s[pre.len()], ("G1 Z0.4".to_string(), Origin::Job(4)));
        assert_eq!(job.index_of_file_line(7), Some(4));
    }

    #[test]
    fn report_gives_advice_when_resends_are_many() {
        let mut st = Stats {
            lines_sent: 1000,
            lines_resent: 10,
            ..Stats::default()
        };
        assert!(!report(&st, 1.0).contains("advice"));
        st.lines_resent = 80;
        let r = report(&st, 1.0);
        assert!(r.contains("resend ratio 8.00%"), "{r}");
        assert!(r.contains("advice: many lines had to be resent"), "{r}");
    }
}
