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

/// Frames as the link has always sent them, recorded from its COBS encoder and nibble-table
/// CRC-32 before the `crc` crate replaced the CRC (commit ed28ddf). The host, the firmware and
/// any user's tool share these bytes: a change here is a protocol change.
#[cfg(test)]
mod golden {
    use super::*;
    use crate::messages::*;

    fn hex(bytes: &[u8]) -> std::string::String {
        bytes.iter().map(|b| std::format!("{b:02x}")).collect()
    }

    fn framed(r: &impl Serialize) -> std::string::String {
        let mut raw = [0u8; MAX_PAYLOAD];
        let mut out = [0u8; MAX_WIRE];
        let n = encode_frame(r, &mut raw, &mut out).unwrap();
        hex(&out[..n])
    }

    #[test]
    fn messages_frame_to_the_recorded_bytes() {
        let mut samples = heapless::Vec::<f64, MAX_BATCH>::new();
        for i in 0..MAX_BATCH {
            samples.push(1.0 + i as f64 * 0.123_456_789).unwrap();
        }
        let mut params = heapless::Vec::<Param, MAX_PARAMS>::new();
        params
            .push(Param {
                name: name_of("k2"),
                value: 2.5,
            })
            .unwrap();
        params
            .push(Param {
                name: name_of("F"),
                value: 3.1,
            })
            .unwrap();
        let mut outputs = [0.0f64; OUTPUT_COUNT];
        for (i, o) in outputs.iter_mut().enumerate() {
            *o = (i as f64 - 7.0) * 0.1;
        }
        let hello = HelloInfo {
            protocol: 2,
            build: label("m4f"),
            board: label("mps2-an386"),
            scalar: label("f32"),
            capabilities: 31,
            max_batch: 32,
            queue: 64,
            clock_hz: 25_000_000,
        };
        let run = RunSpec {
            steps: 1000,
            h: 0.013,
            last_step: 0.0,
            every: 1,
            realtime: true,
            a0: -2.5,
        };
        assert_eq!(framed(&Request::Hello), "000202057d70ef7300");
        assert_eq!(
            framed(&Request::Configure(params)),
            "0007020102026b3201010101011104400146cdcccccccccc0840a1bee75a00"
        );
        assert_eq!(
            framed(&Request::Run(run)),
            "000d0203e80739b4c876be9f8a3f0101010101010103010101010101010704c08751122500"
        );
        assert_eq!(
            framed(&Request::Step(samples)),
            concat!(
                "0004020420010101010149f03f369673d3adf9f13f6c2ce7a65bf3f33fa2c25a7a09edf53fd858ce",
                "4db7e6f73f0eef412165e0f93f4485b5f412dafb3f7a1b29c8c0d3fd3fb0b19c9b6ecdff3ff22388",
                "378ee34a400eef412165e0014028bafb0a3cdd02404485b5f412da03405e506fdee9d604407a1b29",
                "c8c0d3054094e6e2b197d00640b0b19c9b6ecd0740ca7c568545ca0840e547106f1cc709406c13ca",
                "58f3c30a401bde8342cac00b4036a93d2ca1bd0c405174f71578ba0d406c3fb1ff4eb70e40870a6b",
                "e925b40f40d16a92697e5810405e506fdee9d61040ec354c53555511407a1b29c8c0d31140070106",
                "3d2c52124094e6e2b197d0124022ccbf26034f134016c9e70c00",
            )
        );
        assert_eq!(
            framed(&Response::Hello(hello)),
            "0002022002036d34660a6d7073322d616e333836036633321f2040c0f0f50b31f442b400"
        );
        assert_eq!(
            framed(&Response::Error(ErrorInfo::naming(
                ErrorCode::InvalidParameter,
                "k2",
                7
            ))),
            "000c020206026b320764b7e45500"
        );
        let sample = SampleMsg {
            step: 12,
            time: 0.12,
            outputs,
        };
        assert_eq!(
            framed(&Response::Sample(sample)),
            concat!(
                "001c02030cb81e85eb51b8be3f676666666666e6bf343333333333e3bf010101010123e0bf9a9999",
                "999999d9bf343333333333d3bf9a9999999999c9bf9a9999999999b9bf01010101010101219a9999",
                "999999b93f9a9999999999c93f343333333333d33f9a9999999999d93f01010101011fe03f343333",
                "333333e33f676666666666e63f9a9999999999e93f0fd6da3c00",
            )
        );
    }

    /// A payload whose last zero-free run is exactly 254 bytes ends with a 0x01 code byte, as
    /// in the COBS paper (the `cobs` crate's own encoder would leave it out: see cobs.rs).
    #[test]
    fn a_final_254_byte_run_keeps_its_trailing_code() {
        let mut raw = [0u8; MAX_PAYLOAD];
        let mut out = [0u8; MAX_WIRE];
        let mut found = 0;
        for seed in 0..64u32 {
            let body: std::vec::Vec<u8> = (0..249).map(|i| ((i * 13 + seed) % 255 + 1) as u8).collect();
            let n = frame_bytes(1, &body, &mut raw, &mut out).unwrap();
            // A zero-free payload (CRC included): one full block (code 0xFF), then the code 0x01.
            if out[1] == 0xFF {
                assert_eq!(n, 1 + 1 + 254 + 1 + 1);
                assert_eq!(&out[n - 2..n], &[1, 0]);
                found += 1;
            }
        }
        assert!(found > 0);
    }

    #[test]
    fn crc_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }
}
