//! Consistent Overhead Byte Stuffing: removes every 0x00 from a payload so that 0x00 can delimit
//! frames. Both directions bound every index and report failure instead of panicking.
//!
//! Written here rather than taken from the `cobs` crate (0.3, already in the build under
//! postcard), measured on the m4f firmware: its `encode`/`try_encode` leaves out the 0x01 code
//! byte that ends a payload whose last zero-free run is 254 bytes (this encoder, as in the COBS
//! paper, sends it: other bytes on the wire); postcard's COBS flavour sends the same bytes as
//! this one but costs 66 B more flash; the crate's `decode_in_place` adds a panic call site (its
//! indexing), over the ratchet, and its panic-free `DecoderState` 140 B of flash.

/// Largest encoded length of a `n`-byte payload (one code byte per 254 data bytes, plus one).
pub const fn max_encoded_len(n: usize) -> usize {
    n + n / 254 + 1
}

/// Encodes `input` into `out` (no delimiter); the encoded length, or `None` if `out` is too short.
pub fn encode(input: &[u8], out: &mut [u8]) -> Option<usize> {
    let mut code_at = 0usize;
    let mut code = 1u8;
    let mut o = 1usize;
    *out.get_mut(0)? = 0;
    for &b in input {
        if b == 0 {
            *out.get_mut(code_at)? = code;
            code_at = o;
            *out.get_mut(o)? = 0;
            o += 1;
            code = 1;
        } else {
            *out.get_mut(o)? = b;
            o += 1;
            code += 1;
            if code == 0xFF {
                *out.get_mut(code_at)? = code;
                code_at = o;
                *out.get_mut(o)? = 0;
                o += 1;
                code = 1;
            }
        }
    }
    *out.get_mut(code_at)? = code;
    Some(o)
}

/// Decodes `buf[..len]` in place (the output is never longer than the input); the decoded
/// length, or `None` if the bytes are not valid COBS (a zero byte, or a code past the end).
pub fn decode_in_place(buf: &mut [u8], len: usize) -> Option<usize> {
    let len = len.min(buf.len());
    let mut i = 0usize;
    let mut o = 0usize;
    while i < len {
        let code = *buf.get(i)? as usize;
        if code == 0 {
            return None;
        }
        i += 1;
        let end = i + code - 1;
        if end > len {
            return None;
        }
        while i < end {
            let b = *buf.get(i)?;
            if b == 0 {
                return None;
            }
            *buf.get_mut(o)? = b;
            o += 1;
            i += 1;
        }
        if code < 0xFF && i < len {
            *buf.get_mut(o)? = 0;
            o += 1;
        }
    }
    Some(o)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip(data: &[u8]) {
        let mut enc = [0u8; 1200];
        let n = encode(data, &mut enc).unwrap();
        assert!(n <= max_encoded_len(data.len()));
        assert!(!enc[..n].contains(&0), "{data:?} -> {:?}", &enc[..n]);
        let m = decode_in_place(&mut enc, n).unwrap();
        assert_eq!(&enc[..m], data);
    }

    #[test]
    fn round_trips() {
        round_trip(&[]);
        round_trip(&[0]);
        round_trip(&[0, 0]);
        round_trip(&[1, 2, 0, 3]);
        let long: [u8; 1000] = core::array::from_fn(|i| (i % 255 + 1) as u8);
        for n in [253, 254, 255, 256, 508, 509, 1000] {
            round_trip(&long[..n]);
        }
        let mixed: [u8; 600] = core::array::from_fn(|i| (i * 7 % 13) as u8);
        round_trip(&mixed);
    }

    #[test]
    fn rejects_bad_codes() {
        let mut b = [5u8, 1, 2];
        assert_eq!(decode_in_place(&mut b, 3), None);
        let mut b = [2u8, 0, 1];
        assert_eq!(decode_in_place(&mut b, 3), None);
        let mut b = [0u8];
        assert_eq!(decode_in_place(&mut b, 1), None);
    }
}
