//! The frames' CRC: CRC-32/ISO-HDLC (IEEE 802.3, zlib, PNG; reflected polynomial 0xEDB88320,
//! initial value and final XOR 0xFFFFFFFF), sent little-endian: COBS frames carry no integrity
//! check of their own. From the `crc` crate, bit by bit (`NoTable`): its code is smaller than
//! the 16-entry nibble table this link had, and the byte-table variants cost 1 KiB of flash.

use crc::{Crc, NoTable, CRC_32_ISO_HDLC};

static CRC32: Crc<u32, NoTable> = Crc::<u32, NoTable>::new(&CRC_32_ISO_HDLC);

/// CRC-32 of `data` (the check value of `b"123456789"` is `0xCBF4_3926`).
pub fn crc32(data: &[u8]) -> u32 {
    CRC32.checksum(data)
}

#[cfg(test)]
mod tests {
    #[test]
    fn check_value() {
        assert_eq!(super::crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(super::crc32(b""), 0);
    }

    /// The link's hand-written nibble-table CRC-32 before the crate replaced it (ed28ddf).
    fn nibble_table_crc32(data: &[u8]) -> u32 {
        const TABLE: [u32; 16] = {
            let mut t = [0u32; 16];
            let mut i = 0;
            while i < 16 {
                let mut c = i as u32;
                let mut k = 0;
                while k < 4 {
                    c = if c & 1 != 0 { (c >> 1) ^ 0xEDB8_8320 } else { c >> 1 };
                    k += 1;
                }
                t[i] = c;
                i += 1;
            }
            t
        };
        let mut c = !0u32;
        for &b in data {
            c ^= b as u32;
            c = (c >> 4) ^ TABLE[(c & 0xF) as usize];
            c = (c >> 4) ^ TABLE[(c & 0xF) as usize];
        }
        !c
    }

    #[test]
    fn same_as_the_nibble_table_it_replaced() {
        let mut data = [0u8; 700];
        for (i, b) in data.iter_mut().enumerate() {
            *b = (i * 37 % 251) as u8 ^ (i >> 3) as u8;
        }
        for n in 0..data.len() {
            assert_eq!(super::crc32(&data[..n]), nibble_table_crc32(&data[..n]), "length {n}");
            assert_eq!(super::crc32(&data[n..]), nibble_table_crc32(&data[n..]), "from {n}");
        }
    }
}
