//! Marlin's line framing: `N<n> <command>*<cs>`, cs = XOR of every byte before `*`.

/// XOR of every byte, as Marlin computes it over the text before `*`.
pub fn checksum(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0u8, |acc, b| acc ^ b)
}

/// Frames `command` as line `n`: `N<n> <command>*<cs>` (no newline).
pub fn frame(n: i64, command: &str) -> String {
    let body = format!("N{n} {command}");
    let cs = checksum(body.as_bytes());
    format!("{body}*{cs}")
}

/// Length in bytes of the framed line (without the newline), without building it.
pub fn framed_len(n: i64, command: &str) -> usize {
    let body = 1 + n.to_string().len() + 1 + command.len();
    let cs = checksum(format!("N{n} {command}").as_bytes());
    body + 1 + cs.to_string().len()
}

/// Splits a framed line `N<n> <cmd>*<cs>` into its number and command when the
/// checksum is right; `None` otherwise.
pub fn unframe(line: &str) -> Option<(i64, &str)> {
    let (body, cs) = line.rsplit_once('*')?;
    if cs.trim().parse::<u8>().ok()? != checksum(body.as_bytes()) {
        return None;
    }
    let rest = body.strip_prefix('N')?;
    let (num, cmd) = rest.split_once(' ').unwrap_or((rest, ""));
    Some((num.parse().ok()?, cmd.trim()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_vectors() {
        // printing.md, "Serial protocol".
        assert_eq!(frame(0, "M110 N0"), "N0 M110 N0*125");
        assert_eq!(frame(-1, "M110"), "N-1 M110*15");
        assert_eq!(frame(0, "G0 X0"), "N0 G0 X0*97");
        assert_eq!(frame(1, "G28"), "N1 G28*18");
        assert_eq!(frame(49, "M105"), "N49 M105*26");
        assert_eq!(
            frame(12, "G1 X1 Y-11 Z2 F12000"),
            "N12 G1 X1 Y-11 Z2 F12000*27"
        );
    }

    #[test]
    fn framed_len_matches() {
        for (n, c) in [
            (0, "M110 N0"),
            (12345, "G1 X1 Y-11 Z2 F12000"),
            (-1, "M110"),
        ] {
            assert_eq!(framed_len(n, c), frame(n, c).len());
        }
    }

    #[test]
    fn unframe_roundtrip_and_rejects_bad_checksum() {
        assert_eq!(
            unframe("N12 G1 X1 Y-11 Z2 F12000*27"),
            Some((12, "G1 X1 Y-11 Z2 F12000"))
        );
        assert_eq!(unframe("N12 G1 X1 Y-11 Z2 F12000*28"), None);
        assert_eq!(unframe("G1 X1"), None);
    }
}

#[cfg(test)]
mod props {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn any_single_byte_change_breaks_the_checksum(
            n in 0i64..1_000_000,
            cmd in "[ -)+-~]{1,60}",
            pos in 0usize..1000,
            byte in 0x20u8..0x7f,
        ) {
            let cmd = cmd.trim();
            prop_assume!(!cmd.is_empty());
            let framed = frame(n, cmd);
            prop_assert_eq!(unframe(&framed), Some((n, cmd)));
            let mut bytes = framed.clone().into_bytes();
            let i = pos % bytes.len();
            prop_assume!(bytes[i] != byte);
            bytes[i] = byte;
            let changed = String::from_utf8(bytes).unwrap();
            prop_assert_ne!(unframe(&changed), Some((n, cmd)));
        }
    }
}
