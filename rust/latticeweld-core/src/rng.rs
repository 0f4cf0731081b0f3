//! The crate's seeded RNG: xoshiro256++ behind rand's `RngCore`, so that its state can be
//! saved and restored exactly (pickle, deepcopy) and streams are the same on every platform.

use rand::{RngCore, SeedableRng};

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Xoshiro256PlusPlus {
    s: [u64; 4],
}

impl Xoshiro256PlusPlus {
    pub fn state(&self) -> [u64; 4] {
        self.s
    }

    pub fn from_state(s: [u64; 4]) -> Self {
        if s == [0; 4] {
            // The all-zero state is a fixed point of xoshiro; never produce it.
            return Self::seed_from_u64(0);
        }
        Self { s }
    }
}

impl RngCore for Xoshiro256PlusPlus {
    fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 32) as u32
    }

    fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = (s[0].wrapping_add(s[3])).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    fn fill_bytes(&mut self, dest: &mut [u8]) {
        for chunk in dest.chunks_mut(8) {
            let bytes = self.next_u64().to_le_bytes();
            chunk.copy_from_slice(&bytes[..chunk.len()]);
        }
    }
}

impl SeedableRng for Xoshiro256PlusPlus {
    type Seed = [u8; 32];

    fn from_seed(seed: [u8; 32]) -> Self {
        let mut s = [0u64; 4];
        for (i, w) in s.iter_mut().enumerate() {
            *w = u64::from_le_bytes(seed[i * 8..(i + 1) * 8].try_into().expect("8 bytes"));
        }
        Self::from_state(s)
    }

    /// SplitMix64 expansion of a 64-bit seed (the xoshiro authors' recommendation).
    fn seed_from_u64(mut state: u64) -> Self {
        let mut s = [0u64; 4];
        for w in s.iter_mut() {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            *w = z ^ (z >> 31);
        }
        Self { s }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng as _;

    #[test]
    fn state_round_trips_and_streams_are_seeded() {
        let mut a = Xoshiro256PlusPlus::seed_from_u64(7);
        let _: f64 = a.random();
        let mut b = Xoshiro256PlusPlus::from_state(a.state());
        assert_eq!(a.random::<u64>(), b.random::<u64>());
        let mut c = Xoshiro256PlusPlus::seed_from_u64(8);
        assert_ne!(
            Xoshiro256PlusPlus::seed_from_u64(7).random::<u64>(),
            c.random::<u64>()
        );
        let u: f64 = c.random_range(-1.0..1.0);
        assert!((-1.0..1.0).contains(&u));
    }
}
