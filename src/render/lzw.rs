//! GIF's variable-width LZW compression, for a small alphabet.
//!
//! Written by hand because GIF export was spending most of its time here:
//! our frames use at most 32 palette indices, so the dictionary can be a
//! dense table (4096 codes × 32 symbols, child code by direct index) instead
//! of a general tree that is searched for every pixel. The output is the
//! standard GIF image data: the minimum code size byte, then codes packed
//! least significant bit first, starting with a clear code, widening from
//! `min + 1` bits as the dictionary grows (as GIF decoders expect: one bit
//! more once the next free code no longer fits), clearing the dictionary
//! when all 4096 codes are taken, and ending with the end-of-information
//! code. The caller splits it into GIF's 255-byte sub-blocks.

/// The largest code GIF allows, plus one.
const MAX_CODES: usize = 4096;

/// Compresses `data` (every value below `1 << min_code_size`) into `out`,
/// which is cleared first and reused. `min_code_size` is 2..=5; values
/// outside the alphabet are masked into it. `table` is scratch, reused
/// between calls. Cost: O(len) time, a 256 KB table.
pub fn compress(data: &[u8], min_code_size: u8, table: &mut Vec<u16>, out: &mut Vec<u8>) {
    let min = min_code_size.clamp(2, 5);
    let alphabet = 1usize << min;
    let mask = (alphabet - 1) as u8;
    let clear = alphabet as u16;
    let end = clear + 1;
    table.clear();
    table.resize(MAX_CODES * alphabet, 0);
    out.clear();
    out.push(min);
    let mut bits = BitWriter { acc: 0, n: 0, out };
    let mut width = min as u32 + 1;
    let mut next = clear + 2;
    bits.put(clear, width);
    let Some((&first, rest)) = data.split_first() else {
        bits.put(end, width);
        bits.flush();
        return;
    };
    let mut cur = (first & mask) as u16;
    for &b in rest {
        let b = b & mask;
        let slot = cur as usize * alphabet + b as usize;
        let child = table[slot];
        if child != 0 {
            cur = child;
            continue;
        }
        bits.put(cur, width);
        if (next as usize) < MAX_CODES {
            table[slot] = next;
            next += 1;
            // The decoder adds its entry one code later than we do, so it
            // widens when the code after next would not fit.
            if next as u32 > (1 << width) && width < 12 {
                width += 1;
            }
        } else {
            // The dictionary is full: start over.
            bits.put(clear, width);
            table.fill(0);
            width = min as u32 + 1;
            next = clear + 2;
        }
        cur = b as u16;
    }
    bits.put(cur, width);
    // Reading the last code, the decoder adds the entry we never did, and
    // may widen before the end code.
    if next as u32 >= (1 << width) && width < 12 {
        width += 1;
    }
    bits.put(end, width);
    bits.flush();
}

struct BitWriter<'a> {
    acc: u64,
    n: u32,
    out: &'a mut Vec<u8>,
}

impl BitWriter<'_> {
    #[inline]
    fn put(&mut self, code: u16, width: u32) {
        self.acc |= (code as u64) << self.n;
        self.n += width;
        while self.n >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }

    fn flush(&mut self) {
        if self.n > 0 {
            self.out.push(self.acc as u8);
        }
        self.acc = 0;
        self.n = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Decodes with the `gif` crate, as one frame `data.len()` wide.
    fn round_trip(data: &[u8], min: u8) -> Vec<u8> {
        let (mut table, mut out) = (Vec::new(), Vec::new());
        compress(data, min, &mut table, &mut out);
        assert_eq!(out[0], min);
        let (w, h) = if data.len() <= 65535 {
            (data.len().max(1), 1)
        } else {
            (1024, data.len() / 1024)
        };
        assert_eq!(w * h, data.len().max(1));
        let mut gif = Vec::new();
        {
            let palette = [0u8; 3 * 32];
            let mut e = gif::Encoder::new(&mut gif, w as u16, h as u16, &palette).unwrap();
            let frame = gif::Frame {
                width: w as u16,
                height: h as u16,
                buffer: std::borrow::Cow::Owned(out),
                ..gif::Frame::default()
            };
            e.write_lzw_pre_encoded_frame(&frame).unwrap();
        }
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::Indexed);
        let mut d = opts.read_info(&gif[..]).unwrap();
        let f = d.read_next_frame().unwrap().unwrap();
        f.buffer[..data.len()].to_vec()
    }

    #[test]
    fn decodes_to_the_input() {
        let mut seed = 7u32;
        let mut rand = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed
        };
        let noise: Vec<u8> = (0..200_704).map(|_| (rand() % 17) as u8).collect();
        let runs: Vec<u8> = (0..300_032).map(|i| ((i / 997) % 16) as u8).collect();
        let flat = vec![16u8; 1 << 20];
        for data in [&noise[..], &runs[..], &flat[..], &[3u8][..]] {
            assert_eq!(round_trip(data, 5), data);
        }
        // Every length up to a few thousand ends at some width boundary.
        for n in (1..3000).step_by(7) {
            assert_eq!(round_trip(&noise[..n], 5), &noise[..n], "length {n}");
        }
        let small: Vec<u8> = (0..5000).map(|_| (rand() % 4) as u8).collect();
        assert_eq!(round_trip(&small, 2), small);
        // A long run of one value compresses to a few hundred codes.
        let (mut t, mut out) = (Vec::new(), Vec::new());
        compress(&flat, 5, &mut t, &mut out);
        assert!(out.len() < 3000, "{}", out.len());
    }
}
