//! CRC-32C (Castagnoli), the checksum of cache files.
//!
//! The reflected polynomial 0x82F63B78 with initial value and final XOR 0xFFFFFFFF, as in
//! iSCSI, ext4 and SSE 4.2's `crc32` instruction. It detects every error burst of up to 32
//! bits, every error of up to 3 bits in messages up to 2³¹ bits long (Hamming distance 4;
//! 6 up to 5 243 bits), and any other random corruption with probability 1 − 2⁻³².

/// The reflected CRC-32C polynomial.
const POLYNOMIAL: u32 = 0x82F6_3B78;

/// The CRC of every byte value, for byte-at-a-time updates.
const TABLE: [u32; 256] = byte_table();

const fn byte_table() -> [u32; 256] {
    let mut table = [0u32; 256];
    let mut byte = 0;
    while byte < 256 {
        let mut crc = byte as u32;
        let mut bit = 0;
        while bit < 8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ POLYNOMIAL
            } else {
                crc >> 1
            };
            bit += 1;
        }
        table[byte] = crc;
        byte += 1;
    }
    table
}

/// A running CRC-32C over bytes fed in any number of pieces.
#[derive(Clone, Copy, Debug)]
pub(super) struct Crc32c(u32);

impl Crc32c {
    /// The checksum of no bytes yet.
    pub(super) fn new() -> Self {
        Self(!0)
    }

    /// Feeds `bytes`.
    pub(super) fn update(&mut self, bytes: &[u8]) {
        let mut crc = self.0;
        for &byte in bytes {
            crc = TABLE[usize::from(crc as u8 ^ byte)] ^ (crc >> 8);
        }
        self.0 = crc;
    }

    /// The checksum of everything fed so far.
    pub(super) fn finish(self) -> u32 {
        !self.0
    }
}

/// The CRC-32C of `bytes`: the checksum cache files use (`docs/file-format.md`).
pub(crate) fn crc32c(bytes: &[u8]) -> u32 {
    let mut crc = Crc32c::new();
    crc.update(bytes);
    crc.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_published_check_values() {
        assert_eq!(crc32c(b""), 0);
        assert_eq!(crc32c(b"123456789"), 0xE306_9283);
        // RFC 3720, B.4: 32 bytes of zeros, of ones, and ascending.
        assert_eq!(crc32c(&[0u8; 32]), 0x8A91_36AA);
        assert_eq!(crc32c(&[0xFFu8; 32]), 0x62A8_AB43);
        let ascending: Vec<u8> = (0..32).collect();
        assert_eq!(crc32c(&ascending), 0x46DD_794E);
    }

    #[test]
    fn pieces_give_the_same_checksum_as_the_whole() {
        let data: Vec<u8> = (0..1000u32).map(|i| (i * 7 + 3) as u8).collect();
        let mut crc = Crc32c::new();
        for piece in data.chunks(37) {
            crc.update(piece);
        }
        assert_eq!(crc.finish(), crc32c(&data));
    }
}
