//! Framing: `0x00` · COBS(`version` · body · CRC-32 LE) · `0x00`, and a byte-at-a-time decoder
//! that never gets stuck: an over-long frame is discarded up to the next delimiter and reported.

use crate::{cobs, crc::crc32, PROTOCOL_VERSION};
use serde::{de::DeserializeOwned, Serialize};

/// Largest payload (version byte, postcard body and CRC), bytes.
pub const MAX_PAYLOAD: usize = 640;
/// Largest encoded frame between two delimiters, bytes.
pub const MAX_FRAME: usize = cobs::max_encoded_len(MAX_PAYLOAD);
/// Bytes of a frame on the wire at most, both delimiters included.
pub const MAX_WIRE: usize = MAX_FRAME + 2;

/// What is wrong with a received frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameError {
    /// More than [`MAX_FRAME`] bytes before a delimiter.
    Overlong,
    /// Not valid COBS.
    Malformed,
    /// Shorter than a version byte and a CRC.
    Truncated,
    /// The CRC does not match.
    BadCrc,
    /// The CRC matches but the protocol version is another one.
    WrongVersion(u8),
}

/// What is wrong with a frame's body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecodeError {
    /// A message index past the known variants.
    UnknownMessage(u32),
    /// The body does not decode as a message (or has bytes left over).
    Malformed,
}

/// Accumulates received bytes into frames.
pub struct Decoder {
    buf: [u8; MAX_FRAME],
    len: usize,
    overflow: bool,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    pub const fn new() -> Self {
        Decoder {
            buf: [0; MAX_FRAME],
            len: 0,
            overflow: false,
        }
    }

    /// Forgets a partial frame.
    pub fn clear(&mut self) {
        self.len = 0;
        self.overflow = false;
    }

    /// Feeds one byte. At a delimiter that ends a non-empty frame, returns the checked body
    /// (the postcard bytes after the version byte, before the CRC) or why the frame is bad.
    pub fn push(&mut self, byte: u8) -> Option<Result<&[u8], FrameError>> {
        if byte != 0 {
            if !self.overflow {
                match self.buf.get_mut(self.len) {
                    Some(slot) => {
                        *slot = byte;
                        self.len += 1;
                    }
                    None => self.overflow = true,
                }
            }
            return None;
        }
        let len = core::mem::replace(&mut self.len, 0);
        if core::mem::replace(&mut self.overflow, false) {
            return Some(Err(FrameError::Overlong));
        }
        if len == 0 {
            return None;
        }
        Some(check(&mut self.buf, len))
    }
}

fn check(buf: &mut [u8], len: usize) -> Result<&[u8], FrameError> {
    let n = cobs::decode_in_place(buf, len).ok_or(FrameError::Malformed)?;
    let payload = buf.get(..n).ok_or(FrameError::Malformed)?;
    if n < 5 {
        return Err(FrameError::Truncated);
    }
    let (data, tail) = payload.split_at(n - 4);
    let crc = u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    if crc32(data) != crc {
        return Err(FrameError::BadCrc);
    }
    match data.split_first() {
        Some((&v, body)) if v == PROTOCOL_VERSION => Ok(body),
        Some((&v, _)) => Err(FrameError::WrongVersion(v)),
        None => Err(FrameError::Truncated),
    }
}

/// Frames `body` as protocol `version` into `out` (both delimiters included), using `raw` as
/// scratch; the number of bytes, or `None` if a buffer is too short. Tests use other versions.
pub fn frame_bytes(version: u8, body: &[u8], raw: &mut [u8], out: &mut [u8]) -> Option<usize> {
    let n = body.len() + 5;
    let raw = raw.get_mut(..n)?;
    *raw.first_mut()? = version;
    raw.get_mut(1..1 + body.len())?.copy_from_slice(body);
    let crc = crc32(raw.get(..n - 4)?).to_le_bytes();
    raw.get_mut(n - 4..)?.copy_from_slice(&crc);
    *out.first_mut()? = 0;
    let m = cobs::encode(raw, out.get_mut(1..)?)?;
    *out.get_mut(m + 1)? = 0;
    Some(m + 2)
}

/// Encodes a message as a frame of this protocol version into `out`, using `raw` as scratch.
/// `raw` needs the payload's length ([`MAX_PAYLOAD`] always suffices), `out` its encoded length
/// plus two ([`MAX_WIRE`]); `None` if they are too short.
pub fn encode_frame<M: Serialize>(msg: &M, raw: &mut [u8], out: &mut [u8]) -> Option<usize> {
    let cap = raw.len().checked_sub(5)?;
    let (head, rest) = raw.split_first_mut()?;
    let body_len = postcard::to_slice(msg, rest.get_mut(..cap)?).ok()?.len();
    *head = PROTOCOL_VERSION;
    let n = body_len + 5;
    let crc = crc32(raw.get(..n - 4)?).to_le_bytes();
    raw.get_mut(n - 4..n)?.copy_from_slice(&crc);
    *out.first_mut()? = 0;
    let m = cobs::encode(raw.get(..n)?, out.get_mut(1..)?)?;
    *out.get_mut(m + 1)? = 0;
    Some(m + 2)
}

/// Decodes a checked body as a message of an enum with `variants` variants.
pub fn decode_body<T: DeserializeOwned>(body: &[u8], variants: u8) -> Result<T, DecodeError> {
    // The variant index is the leading varint.
    let mut index: u32 = 0;
    for (i, &b) in body.iter().take(5).enumerate() {
        index |= ((b & 0x7F) as u32) << (7 * i);
        if b & 0x80 == 0 {
            break;
        }
    }
    if body.is_empty() {
        return Err(DecodeError::Malformed);
    }
    if index >= variants as u32 {
        return Err(DecodeError::UnknownMessage(index));
    }
    match postcard::take_from_bytes::<T>(body) {
        Ok((msg, [])) => Ok(msg),
        _ => Err(DecodeError::Malformed),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::*;

    fn frames_of(bytes: &[u8]) -> ([Option<Result<Request, FrameError>>; 8], usize) {
        let mut d = Decoder::new();
        let mut out: [Option<Result<Request, FrameError>>; 8] = Default::default();
        let mut n = 0;
        for &b in bytes {
            if let Some(r) = d.push(b) {
                out[n] = Some(r.map(|body| decode_body::<Request>(body, REQUEST_VARIANTS).unwrap()));
                n += 1;
            }
        }
        (out, n)
    }

    #[test]
    fn round_trip_and_errors() {
        let mut raw = [0u8; MAX_PAYLOAD];
        let mut out = [0u8; MAX_WIRE];
        let run = Request::Run(RunSpec {
            steps: 200,
            h: 0.01,
            last_step: 0.0,
            every: 1,
            realtime: false,
            a0: 0.0,
        });
        let n = encode_frame(&run, &mut raw, &mut out).unwrap();
        let good = out[..n].to_vec_like();
        let (f, k) = frames_of(&good.0[..good.1]);
        assert_eq!(k, 1);
        assert_eq!(f[0], Some(Ok(run.clone())));

        // Bad CRC: flip a byte inside.
        let mut bad = good;
        bad.0[3] ^= 0x55;
        if bad.0[3] == 0 {
            bad.0[3] = 1;
        }
        let (f, _) = frames_of(&bad.0[..bad.1]);
        assert!(matches!(
            f[0],
            Some(Err(FrameError::BadCrc)) | Some(Err(FrameError::Malformed))
        ));

        // Wrong version.
        let mut body = [0u8; 64];
        let b = postcard::to_slice(&Request::Hello, &mut body).unwrap().len();
        let n = frame_bytes(9, &body[..b], &mut raw, &mut out).unwrap();
        let (f, _) = frames_of(&out[..n]);
        assert_eq!(f[0], Some(Err(FrameError::WrongVersion(9))));

        // Over-long, then a good frame is still served.
        let mut d = Decoder::new();
        for _ in 0..MAX_FRAME + 10 {
            assert!(d.push(7).is_none());
        }
        assert_eq!(d.push(0).map(|r| r.map(|_| ())), Some(Err(FrameError::Overlong)));
        let mut got = None;
        for &x in &good.0[..good.1] {
            if let Some(r) = d.push(x) {
                got = Some(decode_body::<Request>(r.unwrap(), REQUEST_VARIANTS).unwrap());
            }
        }
        assert_eq!(got, Some(run));
    }

    #[test]
    fn unknown_message() {
        assert_eq!(
            decode_body::<Request>(&[9], REQUEST_VARIANTS),
            Err(DecodeError::UnknownMessage(9))
        );
        assert_eq!(
            decode_body::<Request>(&[], REQUEST_VARIANTS),
            Err(DecodeError::Malformed)
        );
        // Hello with trailing garbage.
        assert_eq!(
            decode_body::<Request>(&[0, 1], REQUEST_VARIANTS),
            Err(DecodeError::Malformed)
        );
    }

    trait ToVecLike {
        fn to_vec_like(&self) -> ([u8; MAX_WIRE], usize);
    }
    impl ToVecLike for [u8] {
        fn to_vec_like(&self) -> ([u8; MAX_WIRE], usize) {
            let mut a = [0u8; MAX_WIRE];
            a[..self.len()].copy_from_slice(self);
            (a, self.len())
        }
    }
}
