use super::*;

fn p(s: &str) -> Command {
    parse(s).unwrap().unwrap()
}

fn canon(s: &str) -> String {
    p(s).to_string()
}

#[test]
fn writer_exact_strings() {
    let mv = Command::Move(Move {
        g: 1,
        x: Some(0.1 + 0.2),
        y: Some(-0.0),
        z: Some(0.2),
        e: Some(0.033_816_3),
        f: Some(1800.0),
    });
    assert_eq!(mv.to_string(), "G1 X0.3 Y0 Z0.2 E0.03382 F1800");
    let mv = Command::Move(Move {
        x: Some(-12.3456),
        f: Some(1e6),
        ..Move::G0
    });
    assert_eq!(mv.to_string(), "G0 X-12.346 F1000000");
    // Rounds to nothing: written as 0, never -0.
    let mv = Command::Move(Move {
        x: Some(-0.0004),
        e: Some(-0.000_004),
        ..Move::G1
    });
    assert_eq!(mv.to_string(), "G1 X0 E0");
    let t = |heater, wait| Command::SetTemperature {
        heater,
        target_c: 205.0,
        wait,
    };
    assert_eq!(t(Heater::Hotend, false).to_string(), "M104 S205");
    assert_eq!(t(Heater::Hotend, true).to_string(), "M109 S205");
    assert_eq!(t(Heater::Bed, false).to_string(), "M140 S205");
    assert_eq!(t(Heater::Bed, true).to_string(), "M190 S205");
    assert_eq!(t(Heater::Chamber, false).to_string(), "M141 S205");
    assert_eq!(t(Heater::Chamber, true).to_string(), "M191 S205");
    assert_eq!(Command::fan_fraction(0, 0.5).to_string(), "M106 S128");
    assert_eq!(Command::fan_fraction(1, 2.0).to_string(), "M106 P1 S255");
    assert_eq!(Command::FanOff { index: 0 }.to_string(), "M107");
    assert_eq!(Command::FanOff { index: 2 }.to_string(), "M107 P2");
    let home = |x, y, z| Command::Home { x, y, z }.to_string();
    assert_eq!(home(false, false, false), "G28");
    assert_eq!(home(true, true, false), "G28 X Y");
    assert_eq!(Command::Dwell { ms: 500 }.to_string(), "G4 P500");
    let g92 = Command::SetPosition {
        x: None,
        y: None,
        z: Some(1.2),
        e: Some(0.0),
    };
    assert_eq!(g92.to_string(), "G92 Z1.2 E0");
    assert_eq!(
        Command::Positioning(Positioning::Relative).to_string(),
        "G91"
    );
    assert_eq!(
        Command::ExtrusionMode(Positioning::Absolute).to_string(),
        "M82"
    );
    assert_eq!(Command::Comment("LAYER:3".into()).to_string(), ";LAYER:3");
    let other = Command::Other(Other {
        code: Code::new('M', 204),
        words: vec![Word::num('S', 1000.0), Word::num('T', 0.1 + 0.2)],
        text: None,
    });
    assert_eq!(other.to_string(), "M204 S1000 T0.3");
}

#[test]
fn fixed_never_writes_exponents() {
    assert_eq!(fixed(1e-7, 3), "0");
    assert_eq!(fixed(123456789.0, 3), "123456789");
    assert_eq!(fixed(2.5e-3, 5), "0.0025");
    assert_eq!(fixed(-0.0, 3), "0");
    assert_eq!(fixed(10.0, 3), "10");
}

#[test]
fn parser_types_what_it_can_and_keeps_the_rest() {
    assert_eq!(
        p("G1 X10.500 y2.0 F1200 ; wall"),
        Command::Move(Move {
            x: Some(10.5),
            y: Some(2.0),
            f: Some(1200.0),
            ..Move::G1
        })
    );
    assert_eq!(canon("G1X1Y2"), "G1 X1 Y2");
    assert_eq!(canon("G1 F600 X-0.0 E+.5"), "G1 X0 E0.5 F600");
    assert_eq!(canon("M109 S205"), "M109 S205");
    assert_eq!(canon("m106 s255"), "M106 S255");
    assert_eq!(canon("M106 P1 S0"), "M106 P1 S0");
    assert_eq!(canon("G28 X0 Y0"), "G28 X Y");
    assert_eq!(canon("G4 S1.5"), "G4 P1500");
    // A dwell in seconds whose milliseconds pass the value limit keeps its
    // own words rather than print a P the parser would refuse.
    let long = canon("G4 S114105");
    assert!(parse(&long).is_ok(), "{long}");
    assert_eq!(canon("G92 E0"), "G92 E0");
    assert_eq!(p(";LAYER:2").layer_marker(), Some(Some(2)));
    assert_eq!(p("; LAYER_CHANGE").layer_marker(), Some(None));
    assert_eq!(
        p(";TYPE:WALL-OUTER"),
        Command::Comment("TYPE:WALL-OUTER".into())
    );
    // More precision than the writer keeps: the words stay as written.
    let c = p("G1 X10.12345 E0.1234567");
    assert!(matches!(c, Command::Other(_)), "{c:?}");
    assert_eq!(c.to_string(), "G1 X10.12345 E0.1234567");
    assert_eq!(c.get('X'), Some(10.12345));
    assert!(c.is_move());
    // Untyped commands keep their words; free text stays verbatim.
    assert_eq!(canon("M204 S1000.1234"), "M204 S1000.1234");
    assert_eq!(canon("M117 Printing  shell"), "M117 Printing  shell");
    assert_eq!(canon("G29.1"), "G29.1");
    assert_eq!(canon("M106"), "M106");
    assert_eq!(canon("M109 R200"), "M109 R200");
    assert_eq!(canon("T1"), "T1");
    assert_eq!(parse("   "), Ok(None));
    assert_eq!(parse(""), Ok(None));
}

#[test]
fn numbers_marlin_cannot_read_are_refused() {
    let e = |s: &str| parse(s).unwrap_err();
    assert_eq!(e("G0 Y1e9"), ParseError::Exponent("Y1e9".into()));
    assert_eq!(e("G1 X1e400"), ParseError::Exponent("X1e400".into()));
    assert_eq!(e("G1 E1e-3"), ParseError::Exponent("E1e-3".into()));
    assert_eq!(e("G1 X+1.5e2"), ParseError::Exponent("X+1.5e2".into()));
    assert_eq!(e("G1 X1E5"), ParseError::Exponent("X1E5".into()));
    assert_eq!(e("G1 X0x10"), ParseError::Hex("X0x10".into()));
    assert_eq!(e("G1 Xnan"), ParseError::NotANumber("Xnan".into()));
    assert_eq!(e("M104 Snan"), ParseError::NotANumber("Snan".into()));
    assert_eq!(e("G1 Xinf"), ParseError::NotANumber("Xinf".into()));
    assert_eq!(e("G1 X-INF"), ParseError::NotANumber("X-INF".into()));
    assert_eq!(e("G1 X1..2"), ParseError::NotANumber("X1..2".into()));
    assert_eq!(e("G1 X1-2"), ParseError::NotANumber("X1-2".into()));
    assert_eq!(e("G1 X-"), ParseError::NotANumber("X-".into()));
    assert_eq!(e("G1 X1#"), ParseError::Unexpected("X1#".into()));
    assert_eq!(e("G1 X1 X2"), ParseError::Repeated('X'));
    assert_eq!(
        e("G1 X20000000"),
        ParseError::OutOfRange("X20000000".into())
    );
    assert_eq!(e("G1 X1é"), ParseError::NonAscii);
    assert_eq!(e("G1 X1\x07"), ParseError::Control(7));
    assert_eq!(e("hello"), ParseError::NotACommand("hello".into()));
    assert_eq!(e("N12 G1 X1"), ParseError::LineNumber("N12".into()));
    assert_eq!(e("G1 X1*27"), ParseError::Checksum("*27".into()));
    // A long word is quoted, not echoed whole.
    let long = format!("G1 X{}", "9".repeat(10_000));
    let msg = e(&long).to_string();
    assert!(msg.len() < 100, "{msg}");
    assert!(msg.contains("X99999999999999999999999…"), "{msg}");
}

#[test]
fn accessors() {
    let l = p("M109 S205");
    assert!(l.is('M', 109));
    assert_eq!(l.get('S'), Some(205.0));
    assert!(l.has('S') && !l.has('R'));
    assert!(p("G0 X1").is_move());
    assert!(p("G28 X").has('X') && !p("G28 X").has('Y'));
    assert_eq!(p("G4 S2").get('P'), Some(2000.0));
    let nan = Move {
        x: Some(f64::NAN),
        ..Move::G1
    };
    assert!(Command::Move(nan).validate().is_err());
}

#[test]
fn reader_streams_results_with_line_numbers() {
    let text = "G28\r\n\n; start\nG1 X1 Y1e3\nG1 X2\n";
    let got: Vec<String> = Reader::new(text.as_bytes())
        .map(|r| match r {
            Ok(l) => format!("{} {}", l.number, l.command),
            Err(e) => e.to_string(),
        })
        .collect();
    assert_eq!(
        got,
        [
            "1 G28",
            "3 ;start",
            "line 4: `Y1e3` has an exponent; Marlin reads no exponents (write the number out)",
            "5 G1 X2",
        ]
    );
    // An endless line is refused without being held whole.
    let mut big = "G1 X".to_string();
    big.push_str(&"1".repeat(MAX_LINE_BYTES * 3));
    big.push_str("\nG1 X3");
    let got: Vec<_> = Reader::new(std::io::BufReader::with_capacity(64, big.as_bytes())).collect();
    assert!(matches!(
        got[0],
        Err(ReadError::Parse {
            line: 1,
            error: ParseError::TooLong
        })
    ));
    assert_eq!(got[1].as_ref().unwrap().command.to_string(), "G1 X3");
}

mod props {
    use super::*;
    use proptest::prelude::*;

    fn coord() -> impl Strategy<Value = Option<f64>> {
        proptest::option::of(prop_oneof![
            -1000.0f64..1000.0,
            (-1_000_000i64..1_000_000).prop_map(|v| v as f64 / 1000.0),
            Just(0.1 + 0.2),
            Just(-0.0),
        ])
    }

    fn command() -> impl Strategy<Value = Command> {
        prop_oneof![
            (
                0u8..2,
                coord(),
                coord(),
                coord(),
                coord(),
                proptest::option::of(1.0f64..20000.0)
            )
                .prop_map(|(g, x, y, z, e, f)| Command::Move(Move {
                    g,
                    x,
                    y,
                    z,
                    e,
                    f
                })),
            (0u8..3, 0.0f64..400.0, any::<bool>()).prop_map(|(h, t, wait)| {
                let heater = [Heater::Hotend, Heater::Bed, Heater::Chamber][h as usize];
                Command::SetTemperature {
                    heater,
                    target_c: t,
                    wait,
                }
            }),
            (0u8..4, any::<u8>()).prop_map(|(index, pwm)| Command::Fan { index, pwm }),
            (0u8..4).prop_map(|index| Command::FanOff { index }),
            (any::<bool>(), any::<bool>(), any::<bool>()).prop_map(|(x, y, z)| Command::Home {
                x,
                y,
                z
            }),
            (0u64..100_000).prop_map(|ms| Command::Dwell { ms }),
            (coord(), coord(), coord(), coord()).prop_map(|(x, y, z, e)| Command::SetPosition {
                x,
                y,
                z,
                e
            }),
            Just(Command::Positioning(Positioning::Absolute)),
            Just(Command::ExtrusionMode(Positioning::Relative)),
            "[A-Z:0-9_ -]{0,20}".prop_map(|c| Command::Comment(c.trim().to_string())),
        ]
    }

    proptest! {
        #![proptest_config(crate::proptest_seed::config(256))]
        #[test]
        fn print_parse_print_is_the_identity(c in command()) {
            let text = c.to_string();
            let back = parse(&text).unwrap().unwrap();
            prop_assert_eq!(back.to_string(), text);
        }

        #[test]
        fn values_round_to_the_stated_precision(x in -1e6f64..1e6, e in -1e4f64..1e4) {
            let c = Command::Move(Move { x: Some(x), e: Some(e), ..Move::G1 });
            let text = c.to_string();
            prop_assert!(!text.contains(['e', 'E'].as_slice()) || text.contains(" E"));
            let back = parse(&text).unwrap().unwrap();
            let (bx, be) = (back.get('X').unwrap(), back.get('E').unwrap());
            // Within half a unit of the last decimal (plus the rounding of the binary value).
            prop_assert!((bx - x).abs() <= 0.5e-3 * (1.0 + 1e-9), "{} -> {}", x, text);
            prop_assert!((be - e).abs() <= 0.5e-5 * (1.0 + 1e-6), "{} -> {}", e, text);
            let decimals = |w: &str| w.split_once('.').map_or(0, |(_, d)| d.len());
            for w in text.split(' ').skip(1) {
                let max = if w.starts_with('E') { E_DECIMALS } else { COORD_DECIMALS };
                prop_assert!(decimals(w) <= max, "{}", w);
                prop_assert!(!w.ends_with('0') || !w.contains('.'), "{}", w);
                prop_assert!(w != "X-0" && w != "E-0", "{}", w);
            }
        }

        #[test]
        fn parsing_arbitrary_text_never_panics(s in "\\PC{0,80}") {
            let _ = parse(&s);
        }
    }
}

#[test]
fn fixed_writes_what_the_standard_formatter_writes() {
    // Values of every size the integer path takes and some it leaves to the
    // formatter; exact ties (0.125 at two decimals) and near ties.
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut values = vec![
        0.0,
        -0.0,
        0.125,
        -0.125,
        2.5,
        0.0005,
        1.0005,
        -0.00049,
        999_999.999_9,
        1e6,
        1e7,
        -3.5e-7,
    ];
    for _ in 0..200_000 {
        let mantissa = (next() % 2_000_000_001) as f64 - 1e9;
        let exp = (next() % 19) as i32 - 15;
        values.push(mantissa * 10f64.powi(exp));
    }
    for v in values {
        for d in 0..=9 {
            assert_eq!(fixed(v, d), fixed_by_format(v, d), "{v:e} at {d} decimals");
        }
    }
}
