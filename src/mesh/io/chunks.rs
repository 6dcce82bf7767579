//! Formatting millions of records in parallel into one ordered stream:
//! chunks are formatted (and, for zip parts, compressed: `deflate.rs`) by
//! the thread pool a window at a time on one thread while the caller's
//! thread writes the window before, so encoding and writing overlap and
//! memory stays bounded.

use rayon::prelude::*;
use std::io::{self, Write};
use std::ops::Range;

/// Records per chunk (a chunk's text is a few MB at most).
pub const CHUNK_RECORDS: usize = 1 << 15;

/// Writes records `0..n` to `out` in order, `format` appending the text of
/// a range of records to a buffer.
pub fn write_records<W, F>(out: &mut W, n: usize, format: F) -> io::Result<()>
where
    W: Write + ?Sized,
    F: Fn(Range<usize>, &mut Vec<u8>) + Sync,
{
    encode_chunks(
        n,
        |r| {
            let mut buf = Vec::new();
            format(r, &mut buf);
            buf
        },
        |buf| out.write_all(&buf),
    )
}

/// The ranges of records `0..n`, a chunk each, encoded on the thread pool
/// (`encode`: format, and compress if the sink wants it) and handed to
/// `put` in order on the caller's thread.
pub fn encode_chunks<E, F, P>(n: usize, encode: F, mut put: P) -> io::Result<()>
where
    E: Send,
    F: Fn(Range<usize>) -> E + Sync,
    P: FnMut(E) -> io::Result<()>,
{
    let chunks = n.div_ceil(CHUNK_RECORDS);
    if chunks <= 1 {
        return put(encode(0..n));
    }
    let window = 2 * rayon::current_num_threads().max(1);
    let encode = &encode;
    std::thread::scope(|scope| {
        // One window in the channel, one being encoded: bounded memory.
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<E>>(1);
        scope.spawn(move || {
            for first in (0..chunks).step_by(window) {
                let encoded: Vec<E> = (first..(first + window).min(chunks))
                    .into_par_iter()
                    .map(|c| encode(c * CHUNK_RECORDS..((c + 1) * CHUNK_RECORDS).min(n)))
                    .collect();
                // The writer stopped (an error): stop encoding.
                if tx.send(encoded).is_err() {
                    return;
                }
            }
        });
        for encoded in rx {
            for e in encoded {
                put(e)?;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_come_out_in_order() {
        let n = 3 * CHUNK_RECORDS + 17;
        let mut out = Vec::new();
        write_records(&mut out, n, |r, buf| {
            for i in r {
                buf.extend_from_slice(format!("{i}\n").as_bytes());
            }
        })
        .unwrap();
        let text = String::from_utf8(out).unwrap();
        let got: Vec<usize> = text.lines().map(|l| l.parse().unwrap()).collect();
        assert_eq!(got, (0..n).collect::<Vec<_>>());
    }

    #[test]
    fn a_failing_writer_stops_the_stream() {
        struct Full(usize);
        impl Write for Full {
            fn write(&mut self, b: &[u8]) -> io::Result<usize> {
                if self.0 < b.len() {
                    return Err(io::Error::new(io::ErrorKind::StorageFull, "full"));
                }
                self.0 -= b.len();
                Ok(b.len())
            }
            fn flush(&mut self) -> io::Result<()> {
                Ok(())
            }
        }
        let err = write_records(&mut Full(1000), 10 * CHUNK_RECORDS, |r, buf| {
            buf.resize(buf.len() + r.len(), b'x')
        })
        .unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::StorageFull);
    }
}
