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

use crate::gcode::command::{Command, Move, Positioning};
use crate::gcode::lint::{Job, MachineLimits};
use crate::gcode::resume;

/// Lift before parking on cancel, mm.
pub const CANCEL_LIFT_MM: f64 = 10.0;
/// Feedrate of the cancel lift, mm/min.
pub const CANCEL_Z_FEED_MM_MIN: f64 = 600.0;
/// Feedrate of the park move, mm/min.
pub const CANCEL_TRAVEL_FEED_MM_MIN: f64 = 3000.0;
/// Resend ratio above which the end report gives advice.
pub const ADVICE_RESEND_RATIO: f64 = 0.05;

/// The stream to send: the job from line index `from` (0 = the whole job),
/// preceded by the resume preamble when resuming.
pub fn job_stream(job: &Job, from: usize) -> Vec<(String, Origin)> {
    let mut out = Vec::new();
    if from > 0 {
        out.extend(
            resume::preamble(job, from)
                .iter()
                .map(|c| (c.to_string(), Origin::Extra)),
        );
    }
    out.extend(
        job.lines
            .iter()
            .enumerate()
            .skip(from)
            .map(|(i, l)| (l.text(), Origin::Job(i))),
    );
    out
}

/// What a cancel sends: heaters off, fan off, lift, park at the front, motors off.
pub fn cancel_sequence(limits: &MachineLimits) -> Vec<Command> {
    let off = |heater| Command::SetTemperature {
        heater,
        target_c: 0.0,
        wait: false,
    };
    vec![
        off(crate::gcode::Heater::Hotend),
        off(crate::gcode::Heater::Bed),
        Command::FanOff { index: 0 },
        Command::Positioning(Positioning::Relative),
        Command::Move(Move {
            z: Some(CANCEL_LIFT_MM),
            f: Some(CANCEL_Z_FEED_MM_MIN),
            ..Move::G1
        }),
        Command::Positioning(Positioning::Absolute),
        Command::Move(Move {
            x: Some(0.0),
            y: Some(limits.bed_y_mm),
            f: Some(CANCEL_TRAVEL_FEED_MM_MIN),
            ..Move::G1
        }),
        Command::Other(crate::gcode::command::Other {
            code: crate::gcode::command::Code::new('M', 84),
            words: Vec::new(),
            text: None,
        }),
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
        assert!(
            s[..pre.len()]
                .iter()
                .zip(&pre)
                .all(|((t, _), c)| *t == c.to_string())
        );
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
