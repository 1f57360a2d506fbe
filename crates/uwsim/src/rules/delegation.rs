//! Random delegation: the central AUV's rule of the random baseline, a uniformly random
//! non-empty team. `hmappo eval`'s random baseline and the Python binding's `central="random"`
//! both draw their teams here.

use rand::Rng;

/// A uniformly random non-empty subset of `n` AUVs (each of the 2ⁿ − 1 equally likely, by
/// rejection of the empty draw).
pub fn random_selection(n: usize, rng: &mut impl Rng) -> Vec<bool> {
    loop {
        let bits: Vec<bool> = (0..n).map(|_| rng.random::<bool>()).collect();
        if bits.iter().any(|&b| b) {
            return bits;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn random_selection_is_never_empty_and_covers_all_subsets() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut seen = std::collections::HashSet::new();
        for _ in 0..2000 {
            let b = random_selection(3, &mut rng);
            assert!(b.iter().any(|&x| x));
            seen.insert(b);
        }
        assert_eq!(seen.len(), 7);
    }
}
