//! Standard output that ends quietly when the reader goes away, and the
//! signals that would otherwise kill the process without a word.

use std::io::Write;

/// `println!` that returns an error instead of panicking (broken pipe).
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::out::write_line(format_args!($($arg)*))?
    };
}

/// `print!` that returns an error instead of panicking.
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::out::write(format_args!($($arg)*))?
    };
}

pub fn write_line(args: std::fmt::Arguments<'_>) -> std::io::Result<()> {
    let mut s = std::io::stdout().lock();
    s.write_fmt(args)?;
    s.write_all(b"\n")
}

pub fn write(args: std::fmt::Arguments<'_>) -> std::io::Result<()> {
    std::io::stdout().lock().write_fmt(args)
}

/// Whether the error is a write to a closed pipe.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Past a file-size limit (`ulimit -f`) the kernel sends SIGXFSZ, which
/// kills the process before it can say why or remove its temporary file;
/// ignored, the write fails with EFBIG and is reported like a full disk.
pub fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_IGN installs no handler
    // and touches no memory; it is done before any thread starts.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}
