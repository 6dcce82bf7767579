//! The `mock-printer` binary: prints its pseudo-terminal path and answers on it.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

#[test]
fn prints_its_path_and_answers_m110_with_advanced_ok() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mock-printer"))
        .arg("--advanced-ok")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut path = String::new();
        BufReader::new(stdout).read_line(&mut path).unwrap();
        let path = path.trim().to_string();
        let mut pty = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .unwrap();
        let mut got = Vec::new();
        let mut buf = [0u8; 256];
        for (line, until) in [
            (&b"N0 M110 N0*125\n"[..], "ok N0"),
            (b"N1 M105*38\n", "ok T:"),
        ] {
            pty.write_all(line).unwrap();
            while !String::from_utf8_lossy(&got).contains(until) {
                let n = pty.read(&mut buf).unwrap();
                got.extend_from_slice(&buf[..n]);
            }
        }
        let _ = tx.send((path, String::from_utf8_lossy(&got).into_owned()));
    });
    let res = rx.recv_timeout(Duration::from_secs(20));
    let _ = child.kill();
    let _ = child.wait();
    let (path, got) = res.expect("mock-printer did not answer within 20 s");
    assert!(path.starts_with("/dev/pts/"), "{path}");
    assert!(got.starts_with("start\n"), "{got}");
    assert!(got.contains("\nok N0 P15 B3\n"), "{got}");
    assert!(
        got.contains("\nok T:20.00 /0.00 B:20.00 /0.00 @:0 B@:0"),
        "{got}"
    );
}

#[test]
fn bad_arguments_exit_2() {
    let out = Command::new(env!("CARGO_BIN_EXE_mock-printer"))
        .args(["--at", "12:explode"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown fault `explode`"));
}
