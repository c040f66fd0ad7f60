//! Shared check for the framer targets: the first byte of the input chooses a chunk size, the
//! rest is the stream. Whole-slice and chunked parsing must agree exactly, and every byte must
//! be accounted for (in a frame or discarded). Any panic is a bug.

use braver_io::framer::{Framer, Protocol};

pub fn check<P: Protocol, const N: usize>(mk: impl Fn() -> Framer<P, N>, data: &[u8])
where
    P::Message: PartialEq + std::fmt::Debug,
{
    let Some((&c, stream)) = data.split_first() else {
        return;
    };
    let chunk = c as usize % 64 + 1;
    let mut whole = mk();
    let mut a = Vec::new();
    whole.feed(stream, |m| a.push(m));
    whole.finish(|m| a.push(m));
    let mut parts = mk();
    let mut b = Vec::new();
    for part in stream.chunks(chunk) {
        parts.feed(part, |m| b.push(m));
    }
    parts.finish(|m| b.push(m));
    assert_eq!(a, b);
    assert_eq!(whole.counters(), parts.counters());
    let c = whole.counters();
    assert_eq!(c.frame_bytes + c.discarded_bytes, stream.len() as u64);
    assert_eq!(c.messages as usize, a.len());
}
