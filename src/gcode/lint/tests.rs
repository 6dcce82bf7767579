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
    let e =
        MachineLimits::from_profile_toml("[machine]\nmax_hotend = 400\n", "p.toml").unwrap_err();
    assert!(e.to_string().contains("max_hotend"), "{e}");
    assert_eq!(l.max_hotend_c, 300.0);
    assert_eq!(l.bed_x_mm, 250.0);
    assert_eq!(l.max_bed_c, 110.0);
    let e = MachineLimits::from_profile_toml("[machine]\nmax_bed_c = -1\n", "p.toml").unwrap_err();
    assert!(e.to_string().contains("machine.max_bed_c"), "{e}");
}

fn problems(text: &str) -> Vec<String> {
    lint(text, &MachineLimits::default())
        .problems
        .iter()
        .map(|p| p.to_string())
        .collect()
}

/// Issue 13: numbers Marlin cannot read were rewritten on the wire
/// (`G0 Y1e9` went out as `G0 Y1 E9`); they are refused, naming line and word.
#[test]
fn numbers_marlin_cannot_read_are_refused_not_rewritten() {
    let text =
        "G90\nG0 Y1e9\nG1 X1e400\nG1 E1e-3\nG1 X+1.5e2\nG1 X0x10\nG1 Xnan\nM104 Snan\nG1 Xinf\n";
    let r = lint(text, &MachineLimits::default());
    assert_eq!(r.job.lines.len(), 1, "only G90 survives");
    let got = problems(text);
    let words = [
        "Y1e9", "X1e400", "E1e-3", "X+1.5e2", "X0x10", "Xnan", "Snan", "Xinf",
    ];
    assert_eq!(got.len(), words.len(), "{got:?}");
    for (i, (p, w)) in got.iter().zip(words).enumerate() {
        assert!(p.starts_with(&format!("line {}: `{w}`", i + 2)), "{p}");
    }
}

/// An independent reading of a word list: each word is a letter and a
/// decimal number, as any firmware's `strtod` reads it.
fn firmware_values(line: &str) -> Vec<(char, f64)> {
    let mut v: Vec<(char, f64)> = line
        .split_whitespace()
        .skip(1)
        .map(|w| {
            let mut c = w.chars();
            let l = c.next().unwrap().to_ascii_uppercase();
            (l, c.as_str().parse::<f64>().unwrap())
        })
        .collect();
    v.sort_by_key(|a| a.0);
    v
}

mod props {
    use super::*;
    use proptest::prelude::*;

    /// A number written the many ways files write it.
    fn written() -> impl Strategy<Value = String> {
        (
            -200_000i64..200_000,
            0usize..7,
            prop_oneof![Just(""), Just("+")],
            0usize..3,
            any::<bool>(),
        )
            .prop_map(|(n, decimals, plus, zeros, lead0)| {
                let v = n as f64 / 10f64.powi(decimals as i32);
                let mut s = format!("{v:.decimals$}");
                s.push_str(&"0".repeat(if decimals > 0 { zeros } else { 0 }));
                if !lead0 {
                    s = s.replacen("0.", ".", 1);
                }
                if v >= 0.0 { format!("{plus}{s}") } else { s }
            })
    }

    proptest! {
        #![proptest_config(crate::proptest_seed::config(256))]
        /// The lint only makes changes that keep every value the firmware reads.
        #[test]
        fn sent_values_are_the_files_values(
            words in proptest::collection::vec((0usize..5, written()), 1..5),
            lower in any::<bool>(),
        ) {
            let mut seen = std::collections::HashSet::new();
            let words: Vec<String> = words
                .into_iter()
                .filter(|(l, _)| seen.insert(*l))
                .map(|(l, v)| format!("{}{v}", ['X', 'Y', 'Z', 'E', 'F'][l]))
                .collect();
            let mut line = format!("G1 {}", words.join(" "));
            if lower {
                line = line.to_ascii_lowercase();
            }
            let limits = MachineLimits {
                bed_x_mm: 1e6,
                bed_y_mm: 1e6,
                bed_z_mm: 1e6,
                ..MachineLimits::default()
            };
            let r = lint(&format!("G91\n{line}\n"), &limits);
            // Negative moves leave the bed; that is another check.
            prop_assert!(r.problems.iter().all(|p| p.message.contains("outside the bed")), "{:?}", r.problems);
            let sent = r.job.lines[1].text();
            prop_assert_eq!(firmware_values(&sent), firmware_values(&line), "{} sent as {}", line, sent);
        }
    }
}

/// Issue 13: a file's own `M110 N0` made the sender resend forever, `M110 N-5`
/// lost every later line. Line numbers, checksums and M110 are the sender's.
#[test]
fn own_line_numbers_checksums_and_m110_are_removed() {
    for m110 in ["M110 N0", "M110 N-5", "N7 M110 N-5*82"] {
        let text = format!("G90\n{m110}\nM104 S200\nN1 G28*18\nG1 X50 F600*91\nM400\n");
        let r = lint(&text, &MachineLimits::default());
        assert!(r.problems.is_empty(), "{:?}", r.problems);
        let sent: Vec<String> = r.job.lines.iter().map(|l| l.text()).collect();
        assert_eq!(sent, ["G90", "M104 S200", "G28", "G1 X50 F600", "M400"]);
        assert!(
            r.fixes
                .iter()
                .any(|f| f.starts_with("1 M110 line(s) removed")),
            "{:?}",
            r.fixes
        );
    }
    // A checksum that does not match its own line: the file is damaged.
    assert_eq!(
        problems("N1 G28*19\n"),
        ["line 1: the line's own checksum `*19` does not match it (the file is damaged)"]
    );
}

/// Issue 13: the lint named the modal X on a line that moves only Z.
#[test]
fn a_z_move_is_not_blamed_for_x() {
    assert_eq!(
        problems("G1 X500\nG1 Z1\nG1 Z300\n"),
        [
            "line 1: move to X500 outside the bed (0..=220 mm)",
            "line 3: move to Z300 outside the bed (0..=250 mm)"
        ]
    );
}

/// Issue 13: `examples/square.gcode` has `;LAYER:0` … `;LAYER:4`: 5 layers, not 4.
#[test]
fn square_example_has_five_layers() {
    let text = include_str!("../../../examples/square.gcode");
    let r = lint(text, &MachineLimits::default());
    assert!(r.problems.is_empty(), "{:?}", r.problems);
    assert_eq!(r.job.layers, 5);
    let last = r.job.lines.iter().rev().find(|l| l.cmd.is_move()).unwrap();
    assert_eq!((last.layer, last.layer_ordinal), (4, 5));
}

/// Issue 13: a 10 000-character word was echoed whole, an out-of-range number
/// printed with 300 digits.
#[test]
fn messages_stay_short() {
    let long = format!("G1 X{}\n", "9".repeat(10_000));
    let huge = format!("M104 S1{}\n", "0".repeat(300));
    let junk = format!("{}\n", "Q".repeat(10_000));
    for text in [long, huge, junk] {
        let p = problems(&text);
        assert_eq!(p.len(), 1);
        assert!(p[0].len() < 120, "{} characters: {}", p[0].len(), p[0]);
    }
    assert_eq!(
        problems("M104 S9999999.5\n"),
        ["line 1: hotend temperature 9999999.5 °C outside 0..=260 °C"]
    );
}
