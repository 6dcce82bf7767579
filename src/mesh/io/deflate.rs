//! One deflate stream compressed on every core, as pigz does: each chunk of
//! records is compressed on its own (raw deflate, ended by a sync flush, so
//! it stops on a byte boundary with no final block) and the pieces are
//! concatenated in order; only the last piece carries the final block. The
//! result is one valid deflate stream; a chunk does not refer back into the
//! one before, which costs well under 1% in size on chunks of megabytes.
//! The CRC-32 of the whole is combined from the chunks' CRCs.

use super::chunks::encode_chunks;
use crc32fast::Hasher;
use flate2::{Compress, Compression, FlushCompress, Status};
use std::io::{self, Write};
use std::ops::Range;

/// Text written through `Write` (the document's frame) is compressed once
/// this much has gathered, on the caller's thread.
const PENDING_BYTES: usize = 1 << 20;

/// A piece of the stream: compressed bytes, and the CRC and length of the
/// text they hold.
pub struct Piece {
    bytes: Vec<u8>,
    crc: Hasher,
    len: u64,
}

/// Compresses `text` as one piece of a raw deflate stream; `last` ends the
/// stream (final block), otherwise the piece ends on a byte boundary.
pub fn compress_piece(text: &[u8], level: u32, last: bool) -> io::Result<Piece> {
    let mut crc = Hasher::new();
    crc.update(text);
    let mut c = Compress::new(Compression::new(level), false);
    let flush = if last {
        FlushCompress::Finish
    } else {
        FlushCompress::Sync
    };
    // Mesh XML compresses about 4:1; the buffer grows if it does not.
    let mut bytes = Vec::with_capacity(text.len() / 3 + 64);
    loop {
        let consumed = c.total_in() as usize;
        let status = c
            .compress_vec(&text[consumed..], &mut bytes, flush)
            .map_err(io::Error::other)?;
        let all_in = c.total_in() as usize == text.len();
        // A flush is complete when all input is in and the output was not
        // filled (zlib's rule); the final block is complete at StreamEnd.
        let done = match status {
            Status::StreamEnd => true,
            _ => !last && all_in && bytes.len() < bytes.capacity(),
        };
        if done {
            break;
        }
        bytes.reserve(bytes.capacity().max(64));
    }
    Ok(Piece {
        bytes,
        crc,
        len: text.len() as u64,
    })
}

/// A raw deflate stream written to `inner`, its pieces compressed in
/// parallel (`write_records`) or, for the small text between them, on this
/// thread (`Write`).
pub struct ParallelDeflate<W: Write> {
    inner: W,
    level: u32,
    pending: Vec<u8>,
    crc: Hasher,
    len: u64,
}

impl<W: Write> ParallelDeflate<W> {
    pub fn new(inner: W, level: u32) -> Self {
        ParallelDeflate {
            inner,
            level,
            pending: Vec::new(),
            crc: Hasher::new(),
            len: 0,
        }
    }

    fn put(&mut self, piece: Piece) -> io::Result<()> {
        self.inner.write_all(&piece.bytes)?;
        self.crc.combine(&piece.crc);
        self.len += piece.len;
        Ok(())
    }

    fn compress_pending(&mut self, last: bool) -> io::Result<()> {
        if self.pending.is_empty() && !last {
            return Ok(());
        }
        let piece = compress_piece(&self.pending, self.level, last)?;
        self.pending.clear();
        self.put(piece)
    }

    /// Records `0..n`, formatted and compressed a chunk at a time on the
    /// thread pool, written in order.
    pub fn write_records<F>(&mut self, n: usize, format: F) -> io::Result<()>
    where
        F: Fn(Range<usize>, &mut Vec<u8>) + Sync,
    {
        self.compress_pending(false)?;
        let level = self.level;
        encode_chunks(
            n,
            |r| {
                let mut text = Vec::new();
                format(r, &mut text);
                compress_piece(&text, level, false)
            },
            |piece| self.put(piece?),
        )
    }

    /// Ends the stream; returns the writer, the CRC-32 and the length of
    /// the uncompressed text.
    pub fn finish(mut self) -> io::Result<(W, u32, u64)> {
        self.compress_pending(true)?;
        Ok((self.inner, self.crc.finalize(), self.len))
    }
}

impl<W: Write> Write for ParallelDeflate<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.pending.extend_from_slice(buf);
        if self.pending.len() >= PENDING_BYTES {
            self.compress_pending(false)?;
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        self.compress_pending(false)?;
        self.inner.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::read::DeflateDecoder;
    use std::io::Read;

    fn inflate(bytes: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        DeflateDecoder::new(bytes)
            .read_to_end(&mut out)
            .expect("one valid deflate stream");
        out
    }

    #[test]
    fn pieces_concatenate_into_one_stream_with_the_whole_crc() {
        let n = 5 * super::super::chunks::CHUNK_RECORDS + 123;
        let mut z = ParallelDeflate::new(Vec::new(), 1);
        z.write_all(b"<head>\n").unwrap();
        z.write_records(n, |r, buf| {
            for i in r {
                buf.extend_from_slice(
                    format!("<v i=\"{i}\" x=\"{}\"/>\n", i * 7919 % 1000).as_bytes(),
                );
            }
        })
        .unwrap();
        z.write_all(b"</head>\n").unwrap();
        let (bytes, crc, len) = z.finish().unwrap();
        let text = inflate(&bytes);
        assert_eq!(len, text.len() as u64);
        // The CRC against crc32fast's of the inflated whole, in one pass.
        assert_eq!(crc, crc32fast::hash(&text));
        let lines: Vec<&str> = std::str::from_utf8(&text).unwrap().lines().collect();
        assert_eq!(lines.len(), n + 2);
        assert_eq!(lines[0], "<head>");
        assert_eq!(
            lines[n],
            format!("<v i=\"{}\" x=\"{}\"/>", n - 1, (n - 1) * 7919 % 1000)
        );
        assert_eq!(lines[n + 1], "</head>");
        // It compresses (the text repeats), so the pieces are not stored.
        assert!(bytes.len() * 3 < text.len());
    }

    #[test]
    fn an_empty_stream_is_a_valid_empty_deflate_stream() {
        let (bytes, crc, len) = ParallelDeflate::new(Vec::new(), 1).finish().unwrap();
        assert_eq!((inflate(&bytes), crc, len), (Vec::new(), 0, 0));
    }

    #[test]
    fn incompressible_text_grows_the_buffer_and_stays_exact() {
        // xorshift bytes: deflate cannot shrink them.
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let text: Vec<u8> = (0..300_000)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x as u8
            })
            .collect();
        let first = compress_piece(&text[..100_000], 6, false).unwrap();
        let last = compress_piece(&text[100_000..], 6, true).unwrap();
        let joined = [first.bytes, last.bytes].concat();
        assert_eq!(inflate(&joined), text);
    }
}
