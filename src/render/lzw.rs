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
/// between calls. Cost: O(len) time, a 256 KB table (zeroed once a call).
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
    let mut dict = Dict {
        table,
        alphabet,
        min,
        next: clear + 2,
        width: min as u32 + 1,
        runs: (0..clear).map(|s| vec![s]).collect(),
        added: vec![0; MAX_CODES],
    };
    bits.put(clear, dict.width);
    let Some((&first, rest)) = data.split_first() else {
        bits.put(end, dict.width);
        bits.flush();
        return;
    };
    // `cur` is the code of the string matched so far; when that string is
    // one symbol `run` repeated `k` times, `k > 0`. Frames hold long runs
    // (unchanged pixels, paper, a pixel morph's flat ink), and LZW matches
    // a run one table lookup per pixel, each waiting on the last: instead a
    // run is matched as far as the table goes in one step, from the codes
    // of `run` repeated (see `Dict::runs`). The codes written are the same.
    let mut cur = (first & mask) as u16;
    let (mut run, mut k) = (first & mask, 1usize);
    let mut i = 0;
    while i < rest.len() {
        let b = rest[i] & mask;
        if k > 0 && b == run {
            let r = run as usize;
            let mut left = rest[i..].iter().take_while(|&&v| v & mask == run).count();
            loop {
                let have = dict.runs[r].len();
                if k + left <= have {
                    cur = dict.runs[r][k + left - 1];
                    k += left;
                    i += left;
                    break;
                }
                // Matched as far as the table goes: one more `run` is not in
                // it, so the longest is written and one longer added.
                let longest = dict.runs[r][have - 1];
                i += have - k;
                left -= have - k;
                if let Some(code) = dict.write_and_grow(&mut bits, longest, run) {
                    dict.runs[r].push(code);
                }
                // That `run` starts the next string.
                (cur, k) = (run as u16, 1);
                i += 1;
                left -= 1;
                if left == 0 {
                    break;
                }
            }
            continue;
        }
        i += 1;
        let child = dict.table[cur as usize * alphabet + b as usize];
        if child != 0 {
            (cur, k) = (child, 0);
            continue;
        }
        dict.write_and_grow(&mut bits, cur, b);
        cur = b as u16;
        (run, k) = (b, 1);
    }
    bits.put(cur, dict.width);
    // Reading the last code, the decoder adds the entry we never did, and
    // may widen before the end code.
    if dict.next as u32 >= (1 << dict.width) && dict.width < 12 {
        dict.width += 1;
    }
    bits.put(end, dict.width);
    bits.flush();
}

/// The dictionary as the encoder grows it: child codes by direct index.
struct Dict<'t> {
    table: &'t mut [u16],
    alphabet: usize,
    min: u8,
    /// The code the next entry gets.
    next: u16,
    /// The bits a code takes now.
    width: u32,
    /// For each symbol, the codes of it repeated 1, 2, … times, as far as
    /// the dictionary holds them (a run's entries only ever grow by one
    /// more of the symbol, so they are always the first n).
    runs: Vec<Vec<u16>>,
    /// By code, the index in `table` where that code was added: a clear
    /// zeroes only the cells of the codes given since the last (at most
    /// 4094) instead of the whole 256 KB table, which a frame's data fills
    /// and clears a dozen times.
    added: Vec<u32>,
}

impl Dict<'_> {
    /// Writes `cur`, the longest match, and adds it followed by `sym` as
    /// the next code, returned; when the dictionary is full, starts it over
    /// instead (`None`).
    #[inline]
    fn write_and_grow(&mut self, bits: &mut BitWriter, cur: u16, sym: u8) -> Option<u16> {
        bits.put(cur, self.width);
        if (self.next as usize) < MAX_CODES {
            let code = self.next;
            let at = cur as usize * self.alphabet + sym as usize;
            self.table[at] = code;
            self.added[code as usize] = at as u32;
            self.next += 1;
            // The decoder adds its entry one code later than we do, so it
            // widens when the code after next would not fit.
            if self.next as u32 > (1 << self.width) && self.width < 12 {
                self.width += 1;
            }
            Some(code)
        } else {
            self.restart(bits);
            None
        }
    }

    /// Writes a clear code and empties the dictionary (all its codes are
    /// taken). Once every 4000 codes or so: kept out of the loop.
    #[cold]
    #[inline(never)]
    fn restart(&mut self, bits: &mut BitWriter) {
        let clear = self.alphabet as u16;
        bits.put(clear, self.width);
        for &at in &self.added[clear as usize + 2..] {
            self.table[at as usize] = 0;
        }
        self.width = self.min as u32 + 1;
        self.next = clear + 2;
        self.runs.iter_mut().for_each(|r| r.truncate(1));
    }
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

    /// Textbook GIF LZW with a hash map for the dictionary, one lookup per
    /// value: the reference for the codes.
    fn reference(data: &[u8], min: u8) -> Vec<u8> {
        use std::collections::HashMap;
        let first_code = 1u16 << min;
        let mut out = vec![min];
        let mut bits = BitWriter {
            acc: 0,
            n: 0,
            out: &mut out,
        };
        let fresh = || {
            (
                HashMap::<(u16, u8), u16>::new(),
                first_code + 2,
                min as u32 + 1,
            )
        };
        let (mut dict, mut next, mut width) = fresh();
        bits.put(first_code, width);
        let symbol = |v: u8| v & (first_code as u8 - 1);
        let mut cur: Option<u16> = None;
        for &v in data {
            let v = symbol(v);
            let Some(c) = cur else {
                cur = Some(v as u16);
                continue;
            };
            if let Some(&longer) = dict.get(&(c, v)) {
                cur = Some(longer);
                continue;
            }
            bits.put(c, width);
            if (next as usize) < MAX_CODES {
                dict.insert((c, v), next);
                next += 1;
                if next as u32 > (1 << width) && width < 12 {
                    width += 1;
                }
            } else {
                bits.put(first_code, width);
                (dict, next, width) = fresh();
            }
            cur = Some(v as u16);
        }
        if let Some(c) = cur {
            bits.put(c, width);
            if next as u32 >= (1 << width) && width < 12 {
                width += 1;
            }
        }
        bits.put(first_code + 1, width);
        bits.flush();
        out
    }

    /// A deterministic xorshift32 source from `seed`.
    fn xorshift(mut seed: u32) -> impl FnMut() -> u32 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed
        }
    }

    #[test]
    fn runs_matched_in_one_step_write_the_same_codes() {
        let mut rand = xorshift(11);
        // Runs of every length, of a few values, with noise between; long
        // enough to fill the dictionary many times; and values past the
        // alphabet.
        let mut mixed = Vec::new();
        while mixed.len() < 600_000 {
            let v = (rand() % 5) as u8;
            let n = match rand() % 4 {
                0 => 1,
                1 => (rand() % 8) as usize,
                2 => (rand() % 200) as usize,
                _ => (rand() % 5000) as usize,
            };
            mixed.extend(std::iter::repeat_n(v, n));
        }
        let flat = vec![16u8; 3 << 20];
        let wild: Vec<u8> = (0..50_000).map(|_| (rand() % 256) as u8).collect();
        for (data, min) in [
            (&mixed[..], 5),
            (&mixed[..], 3),
            (&flat[..], 5),
            (&wild[..], 5),
            (&wild[..], 2),
        ] {
            for n in [0, 1, 2, 3, 100, 4097, data.len()] {
                let n = n.min(data.len());
                let (mut t, mut a) = (Vec::new(), Vec::new());
                compress(&data[..n], min, &mut t, &mut a);
                let b = reference(&data[..n], min);
                assert!(
                    a == b,
                    "{n} values at min {min}: {} and {} bytes",
                    a.len(),
                    b.len()
                );
            }
        }
    }

    #[test]
    fn decodes_to_the_input() {
        let mut rand = xorshift(7);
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
