//! The sensors' and the truth's random streams: `rand_chacha` 0.3's [`ChaCha8Rng`] key
//! stream word for word, eight blocks a refill instead of four.
//!
//! Why: the simulator draws ≈ 1 000 normals per simulated second (and the field scenario's
//! thrust noise and gust ≈ 900 more), one 64-bit word each, and `rand_chacha` refills its
//! four-block buffer through `ppv-lite86`'s AVX2 copy (picked at run time, its `std` feature
//! is on): four blocks in two 256-bit registers a row, one chain of dependent
//! add–xor–rotates two registers wide with the diagonal shuffles in between, 421
//! instructions a refill (callgrind), 12 % of the simulation's time by `perf`.
//! [`SensorRng`] computes eight blocks at once with one 256-bit register per state word
//! (lane j = block j: no diagonal shuffles, eight independent quarter-rounds to overlap),
//! then transposes them into the stream's order: 746 instructions for eight blocks against
//! 842 for two refills of four, callgrind of the 300 s paper simulation 85.89 M → 84.61 M,
//! 0.962× the time (100 interleaved pairs; PERFORMANCE.md). The words are the same (the same
//! key, 64-bit block counter and stream id, the same ChaCha8 rounds), so every seeded figure
//! stays what it was: tests check the words against `ChaCha8Rng` across refills, from odd
//! positions and through a serialised snapshot.
//!
//! The serialised form is `ChaCha8Rng`'s (`{seed, stream, word_pos}`): a snapshot taken
//! before this type (the mission FMU's state) restores into it and back, the same bytes.
//!
//! The portable copy (no AVX2) computes the same eight blocks one at a time.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Blocks a refill.
const BLOCKS: usize = 8;
/// Words of the buffer.
const WORDS: usize = 16 * BLOCKS;
/// ChaCha8: four double rounds.
const DOUBLE_ROUNDS: usize = 4;
/// "expand 32-byte k".
const SIGMA: [u32; 4] = [0x6170_7865, 0x3320_646e, 0x7962_2d32, 0x6b20_6574];

/// The buffer, 32-byte aligned for the AVX2 stores.
#[derive(Clone)]
#[repr(align(32))]
struct Buffer([u32; WORDS]);

/// `ChaCha8Rng`'s stream (see the module doc): the same words from the same seed, stream id
/// and position, eight blocks computed a refill.
#[derive(Clone)]
pub struct SensorRng {
    buf: Buffer,
    /// The next word of `buf` to hand out (`WORDS`: none left).
    index: usize,
    /// The block counter of the block after the buffer's last.
    next_block: u64,
    key: [u32; 8],
    stream: u64,
}

impl SensorRng {
    /// The stream of `seed` (key bytes), stream id `stream`, from word `word_pos` on (as
    /// `ChaCha8Rng::set_word_pos`: modulo 2⁶⁸).
    pub fn new(seed: [u8; 32], stream: u64, word_pos: u128) -> Self {
        let key = std::array::from_fn(|i| {
            u32::from_le_bytes([
                seed[4 * i],
                seed[4 * i + 1],
                seed[4 * i + 2],
                seed[4 * i + 3],
            ])
        });
        let mut r = Self {
            buf: Buffer([0; WORDS]),
            index: WORDS,
            next_block: (word_pos / 16) as u64,
            key,
            stream,
        };
        let within = (word_pos % 16) as usize;
        if within != 0 {
            r.refill();
            r.index = within;
        }
        r
    }

    /// The key bytes (`ChaCha8Rng::get_seed`).
    pub fn get_seed(&self) -> [u8; 32] {
        let mut seed = [0u8; 32];
        for (i, k) in self.key.iter().enumerate() {
            seed[4 * i..4 * i + 4].copy_from_slice(&k.to_le_bytes());
        }
        seed
    }

    /// The stream id (`ChaCha8Rng::get_stream`).
    pub fn get_stream(&self) -> u64 {
        self.stream
    }

    /// The position in the stream, in 32-bit words (`ChaCha8Rng::get_word_pos`).
    pub fn get_word_pos(&self) -> u128 {
        let start = self.next_block.wrapping_sub(BLOCKS as u64);
        let block = start.wrapping_add((self.index / 16) as u64);
        u128::from(block) * 16 + (self.index % 16) as u128
    }

    /// Computes the next eight blocks into the buffer (the index is the caller's).
    #[inline(never)]
    #[allow(
        unsafe_code,
        reason = "the AVX2 copy of the rounds, called after a run-time CPU check"
    )]
    fn refill(&mut self) {
        let counter = self.next_block;
        self.next_block = counter.wrapping_add(BLOCKS as u64);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked at run time just above).
            unsafe { avx2::blocks(&self.key, self.stream, counter, &mut self.buf.0) };
            return;
        }
        blocks_portable(&self.key, self.stream, counter, &mut self.buf.0);
    }
}

impl From<ChaCha8Rng> for SensorRng {
    fn from(r: ChaCha8Rng) -> Self {
        Self::new(r.get_seed(), r.get_stream(), r.get_word_pos())
    }
}

impl From<&SensorRng> for ChaCha8Rng {
    fn from(r: &SensorRng) -> Self {
        let mut c = ChaCha8Rng::from_seed(r.get_seed());
        c.set_stream(r.get_stream());
        c.set_word_pos(r.get_word_pos());
        c
    }
}

impl RngCore for SensorRng {
    #[inline]
    fn next_u32(&mut self) -> u32 {
        if self.index >= WORDS {
            self.refill();
            self.index = 0;
        }
        let w = self.buf.0[self.index];
        self.index += 1;
        w
    }

    /// Two consecutive words, the first the low half (as `rand_core`'s `BlockRng`, across a
    /// refill too).
    #[inline]
    fn next_u64(&mut self) -> u64 {
        let i = self.index;
        if i < WORDS - 1 {
            self.index = i + 2;
            u64::from(self.buf.0[i]) | (u64::from(self.buf.0[i + 1]) << 32)
        } else if i >= WORDS {
            self.refill();
            self.index = 2;
            u64::from(self.buf.0[0]) | (u64::from(self.buf.0[1]) << 32)
        } else {
            let lo = u64::from(self.buf.0[WORDS - 1]);
            self.refill();
            self.index = 1;
            lo | (u64::from(self.buf.0[0]) << 32)
        }
    }

    /// Whole words in order, little-endian; a last partial word's rest is dropped (as
    /// `BlockRng::fill_bytes`).
    fn fill_bytes(&mut self, dest: &mut [u8]) {
        for chunk in dest.chunks_mut(4) {
            let w = self.next_u32().to_le_bytes();
            chunk.copy_from_slice(&w[..chunk.len()]);
        }
    }

    fn try_fill_bytes(&mut self, dest: &mut [u8]) -> Result<(), rand::Error> {
        self.fill_bytes(dest);
        Ok(())
    }
}

impl std::fmt::Debug for SensorRng {
    /// Like `ChaCha8Rng`'s, without the state.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SensorRng {{}}")
    }
}

impl PartialEq for SensorRng {
    /// The same stream at the same position.
    fn eq(&self, other: &Self) -> bool {
        self.key == other.key
            && self.stream == other.stream
            && self.get_word_pos() == other.get_word_pos()
    }
}

impl Eq for SensorRng {}

/// `rand_chacha`'s serialised form of a `ChaCha8Rng` (its private `abstract8::ChaCha8Rng`),
/// field for field.
#[derive(Serialize, Deserialize)]
#[serde(rename = "ChaCha8Rng")]
struct Abstract {
    seed: [u8; 32],
    stream: u64,
    word_pos: u128,
}

impl Serialize for SensorRng {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        Abstract {
            seed: self.get_seed(),
            stream: self.stream,
            word_pos: self.get_word_pos(),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for SensorRng {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let a = Abstract::deserialize(d)?;
        Ok(Self::new(a.seed, a.stream, a.word_pos))
    }
}

/// One quarter round on words a, b, c, d of `x`.
#[inline(always)]
fn quarter(x: &mut [u32; 16], a: usize, b: usize, c: usize, d: usize) {
    x[a] = x[a].wrapping_add(x[b]);
    x[d] = (x[d] ^ x[a]).rotate_left(16);
    x[c] = x[c].wrapping_add(x[d]);
    x[b] = (x[b] ^ x[c]).rotate_left(12);
    x[a] = x[a].wrapping_add(x[b]);
    x[d] = (x[d] ^ x[a]).rotate_left(8);
    x[c] = x[c].wrapping_add(x[d]);
    x[b] = (x[b] ^ x[c]).rotate_left(7);
}

/// The input block of block counter `counter`.
#[inline(always)]
fn input(key: &[u32; 8], stream: u64, counter: u64) -> [u32; 16] {
    let mut x = [0u32; 16];
    x[..4].copy_from_slice(&SIGMA);
    x[4..12].copy_from_slice(key);
    x[12] = counter as u32;
    x[13] = (counter >> 32) as u32;
    x[14] = stream as u32;
    x[15] = (stream >> 32) as u32;
    x
}

/// Blocks `counter` … `counter + 7` (wrapping) into `out`, one at a time.
fn blocks_portable(key: &[u32; 8], stream: u64, counter: u64, out: &mut [u32; WORDS]) {
    for (j, block) in out.chunks_exact_mut(16).enumerate() {
        let s = input(key, stream, counter.wrapping_add(j as u64));
        let mut x = s;
        for _ in 0..DOUBLE_ROUNDS {
            quarter(&mut x, 0, 4, 8, 12);
            quarter(&mut x, 1, 5, 9, 13);
            quarter(&mut x, 2, 6, 10, 14);
            quarter(&mut x, 3, 7, 11, 15);
            quarter(&mut x, 0, 5, 10, 15);
            quarter(&mut x, 1, 6, 11, 12);
            quarter(&mut x, 2, 7, 8, 13);
            quarter(&mut x, 3, 4, 9, 14);
        }
        for i in 0..16 {
            block[i] = x[i].wrapping_add(s[i]);
        }
    }
}

/// The eight blocks with one AVX2 register per state word, lane j holding block j.
#[cfg(target_arch = "x86_64")]
#[allow(
    unsafe_code,
    reason = "AVX2 stores into the buffer, behind the caller's run-time CPU check"
)]
mod avx2 {
    use super::{SIGMA, WORDS};
    use std::arch::x86_64::*;

    /// x ⋘ 16 and x ⋘ 8 as byte shuffles, x ⋘ 12 and x ⋘ 7 as two shifts and an or.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn shuffle(x: __m256i, m: __m256i) -> __m256i {
        _mm256_shuffle_epi8(x, m)
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn rotl<const L: i32, const R: i32>(x: __m256i) -> __m256i {
        _mm256_or_si256(_mm256_slli_epi32::<L>(x), _mm256_srli_epi32::<R>(x))
    }

    /// One quarter round on the words a, b, c, d of all eight blocks.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn quarter(x: &mut [__m256i; 16], [a, b, c, d]: [usize; 4], r16: __m256i, r8: __m256i) {
        x[a] = _mm256_add_epi32(x[a], x[b]);
        x[d] = shuffle(_mm256_xor_si256(x[d], x[a]), r16);
        x[c] = _mm256_add_epi32(x[c], x[d]);
        x[b] = rotl::<12, 20>(_mm256_xor_si256(x[b], x[c]));
        x[a] = _mm256_add_epi32(x[a], x[b]);
        x[d] = shuffle(_mm256_xor_si256(x[d], x[a]), r8);
        x[c] = _mm256_add_epi32(x[c], x[d]);
        x[b] = rotl::<7, 25>(_mm256_xor_si256(x[b], x[c]));
    }

    /// A column round and a diagonal round.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn double_round(x: &mut [__m256i; 16], r16: __m256i, r8: __m256i) {
        quarter(x, [0, 4, 8, 12], r16, r8);
        quarter(x, [1, 5, 9, 13], r16, r8);
        quarter(x, [2, 6, 10, 14], r16, r8);
        quarter(x, [3, 7, 11, 15], r16, r8);
        quarter(x, [0, 5, 10, 15], r16, r8);
        quarter(x, [1, 6, 11, 12], r16, r8);
        quarter(x, [2, 7, 8, 13], r16, r8);
        quarter(x, [3, 4, 9, 14], r16, r8);
    }

    /// The 8 × 8 transpose of words `rows` (row i: word i of blocks 0–7): element j of the
    /// result holds block j's eight words.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn transpose(r: [__m256i; 8]) -> [__m256i; 8] {
        let t0 = _mm256_unpacklo_epi32(r[0], r[1]);
        let t1 = _mm256_unpackhi_epi32(r[0], r[1]);
        let t2 = _mm256_unpacklo_epi32(r[2], r[3]);
        let t3 = _mm256_unpackhi_epi32(r[2], r[3]);
        let t4 = _mm256_unpacklo_epi32(r[4], r[5]);
        let t5 = _mm256_unpackhi_epi32(r[4], r[5]);
        let t6 = _mm256_unpacklo_epi32(r[6], r[7]);
        let t7 = _mm256_unpackhi_epi32(r[6], r[7]);
        let u0 = _mm256_unpacklo_epi64(t0, t2);
        let u1 = _mm256_unpackhi_epi64(t0, t2);
        let u2 = _mm256_unpacklo_epi64(t1, t3);
        let u3 = _mm256_unpackhi_epi64(t1, t3);
        let u4 = _mm256_unpacklo_epi64(t4, t6);
        let u5 = _mm256_unpackhi_epi64(t4, t6);
        let u6 = _mm256_unpacklo_epi64(t5, t7);
        let u7 = _mm256_unpackhi_epi64(t5, t7);
        [
            _mm256_permute2x128_si256::<0x20>(u0, u4),
            _mm256_permute2x128_si256::<0x20>(u1, u5),
            _mm256_permute2x128_si256::<0x20>(u2, u6),
            _mm256_permute2x128_si256::<0x20>(u3, u7),
            _mm256_permute2x128_si256::<0x31>(u0, u4),
            _mm256_permute2x128_si256::<0x31>(u1, u5),
            _mm256_permute2x128_si256::<0x31>(u2, u6),
            _mm256_permute2x128_si256::<0x31>(u3, u7),
        ]
    }

    /// [`super::blocks_portable`]'s eight blocks, the same words.
    #[target_feature(enable = "avx2")]
    pub(super) fn blocks(key: &[u32; 8], stream: u64, counter: u64, out: &mut [u32; WORDS]) {
        let lane = |j: u64| counter.wrapping_add(j);
        let lo = |j: u64| lane(j) as u32 as i32;
        let hi = |j: u64| (lane(j) >> 32) as u32 as i32;
        let ctr_lo = _mm256_setr_epi32(lo(0), lo(1), lo(2), lo(3), lo(4), lo(5), lo(6), lo(7));
        let ctr_hi = _mm256_setr_epi32(hi(0), hi(1), hi(2), hi(3), hi(4), hi(5), hi(6), hi(7));
        let mut s = [_mm256_setzero_si256(); 16];
        for i in 0..4 {
            s[i] = _mm256_set1_epi32(SIGMA[i] as i32);
        }
        for i in 0..8 {
            s[4 + i] = _mm256_set1_epi32(key[i] as i32);
        }
        s[12] = ctr_lo;
        s[13] = ctr_hi;
        s[14] = _mm256_set1_epi32(stream as u32 as i32);
        s[15] = _mm256_set1_epi32((stream >> 32) as u32 as i32);
        // byte shuffles: each 32-bit word's bytes rotated left by 2 and by 1
        let r16 = _mm256_setr_epi8(
            2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11,
            8, 9, 14, 15, 12, 13,
        );
        let r8 = _mm256_setr_epi8(
            3, 0, 1, 2, 7, 4, 5, 6, 11, 8, 9, 10, 15, 12, 13, 14, 3, 0, 1, 2, 7, 4, 5, 6, 11, 8, 9,
            10, 15, 12, 13, 14,
        );
        let mut x = s;
        // ChaCha8's four double rounds, written out (the rolled loop was as many
        // instructions and, in one comparison, slower)
        double_round(&mut x, r16, r8);
        double_round(&mut x, r16, r8);
        double_round(&mut x, r16, r8);
        double_round(&mut x, r16, r8);
        let mut f = x;
        for i in 0..4 {
            f[i] = _mm256_add_epi32(x[i], _mm256_set1_epi32(SIGMA[i] as i32));
        }
        for i in 0..8 {
            f[4 + i] = _mm256_add_epi32(x[4 + i], _mm256_set1_epi32(key[i] as i32));
        }
        f[12] = _mm256_add_epi32(x[12], ctr_lo);
        f[13] = _mm256_add_epi32(x[13], ctr_hi);
        f[14] = _mm256_add_epi32(x[14], _mm256_set1_epi32(stream as u32 as i32));
        f[15] = _mm256_add_epi32(x[15], _mm256_set1_epi32((stream >> 32) as u32 as i32));
        let first = transpose([f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]]);
        let second = transpose([f[8], f[9], f[10], f[11], f[12], f[13], f[14], f[15]]);
        let p = out.as_mut_ptr();
        for j in 0..8 {
            // SAFETY: `out` has 128 words; block j's words 16j … 16j + 15 are in range
            // (j < 8), and `storeu` has no alignment requirement.
            unsafe {
                _mm256_storeu_si256(p.add(16 * j).cast(), first[j]);
                _mm256_storeu_si256(p.add(16 * j + 8).cast(), second[j]);
            }
        }
    }
}

/// The RNG of stream `id` under `seed` ([`super::rng`]'s stream).
pub fn rng(seed: u64, id: u64) -> SensorRng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(id);
    SensorRng::new(r.get_seed(), id, 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Words drawn from both, in a mix of 32- and 64-bit draws that crosses refills at odd
    /// word positions, from several seeds, streams and starting positions.
    #[test]
    fn the_same_words_as_chacha8rng() {
        for (seed, stream, start) in [
            (1u64, 1u64, 0u128),
            (7, 3000, 5),
            (42, 2001, 127),
            (3, 0, 16 * 7 + 15),
            (u64::MAX, u64::MAX, (1u128 << 68) - 40),
        ] {
            let mut c = ChaCha8Rng::seed_from_u64(seed);
            c.set_stream(stream);
            c.set_word_pos(start);
            let mut s = SensorRng::from(c.clone());
            assert_eq!(s.get_word_pos(), c.get_word_pos());
            for k in 0..3000usize {
                match k % 7 {
                    0 | 3 => assert_eq!(s.next_u32(), c.next_u32(), "seed {seed} word {k}"),
                    5 => {
                        let (mut a, mut b) = ([0u8; 7], [0u8; 7]);
                        s.fill_bytes(&mut a);
                        c.fill_bytes(&mut b);
                        assert_eq!(a, b);
                    }
                    _ => assert_eq!(s.next_u64(), c.next_u64(), "seed {seed} word {k}"),
                }
                assert_eq!(s.get_word_pos(), c.get_word_pos());
            }
            assert_eq!(s.get_seed(), c.get_seed());
            assert_eq!(s.get_stream(), c.get_stream());
        }
    }

    /// The portable copy gives the AVX2 copy's words (on a machine without AVX2 the first
    /// test covers the portable copy alone).
    #[test]
    fn portable_and_avx2_agree() {
        let key = [1, 0xdead_beef, 3, 4, 5, 6, 7, u32::MAX];
        for counter in [0u64, 5, u64::MAX - 3, 1 << 32] {
            let mut a = [0u32; WORDS];
            blocks_portable(&key, 0x1234_5678_9abc, counter, &mut a);
            let mut s = SensorRng::new([0; 32], 0, 0);
            s.key = key;
            s.stream = 0x1234_5678_9abc;
            s.next_block = counter;
            s.refill();
            assert_eq!(s.buf.0, a, "counter {counter}");
        }
    }

    /// `rng` is `sensors::rng`'s stream, and a postcard snapshot of either is the other's
    /// bytes and restores to the same words.
    #[test]
    fn the_same_snapshot_as_chacha8rng() {
        let mut c = super::super::rng(9, 1000);
        let mut s = rng(9, 1000);
        for used in [0usize, 1, 2, 63, 64, 129, 300] {
            while (s.get_word_pos() as usize) < used {
                assert_eq!(s.next_u32(), c.next_u32());
            }
            let bs = postcard::to_allocvec(&s).unwrap();
            assert_eq!(bs, postcard::to_allocvec(&c).unwrap(), "after {used} words");
            let mut s2: SensorRng = postcard::from_bytes(&bs).unwrap();
            let mut c2: ChaCha8Rng = postcard::from_bytes(&bs).unwrap();
            assert_eq!(s2, s);
            assert_eq!(ChaCha8Rng::from(&s2), c2);
            for _ in 0..200 {
                assert_eq!(s2.next_u64(), c2.next_u64());
            }
        }
    }
}
