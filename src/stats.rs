//! Small statistics over slices, one home for each: mean, median, the upper median in linear time,
//! the index of the smallest value, and a sort in `f64::total_cmp`'s order on integer keys.

/// Mean of a slice (NaN when empty).
pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Median of a slice: the middle value, or the mean of the two middle ones (NaN when empty).
pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    if s.len() % 2 == 1 {
        s[m]
    } else {
        (s[m - 1] + s[m]) / 2.0
    }
}

/// The upper median, the value of rank len / 2 (None when empty), in linear time; reorders `v`.
pub fn upper_median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mid = v.len() / 2;
    v.select_nth_unstable_by(mid, f64::total_cmp);
    Some(v[mid])
}

/// Sorts `v` in the order of [`f64::total_cmp`], with the same result bit for bit as
/// `v.sort_unstable_by(f64::total_cmp)` (values equal in that order have the same bits), but each
/// value's integer key is made once rather than at every comparison.
pub fn sort_total(v: &mut [f64]) {
    // SAFETY: f64 and i64 have the same size and alignment, and every bit pattern is a valid value
    // of both; `v` is borrowed mutably for the life of `keys`.
    let keys = unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr().cast::<i64>(), v.len()) };
    keys.iter_mut().for_each(|k| *k = total_key(*k));
    keys.sort_unstable();
    // The key map is its own inverse.
    keys.iter_mut().for_each(|k| *k = total_key(*k));
}

/// `f64::total_cmp`'s integer key of a value's bits: negative values' magnitude bits flipped, so
/// that the keys compare as signed integers in the values' total order.
#[inline]
fn total_key(bits: i64) -> i64 {
    bits ^ ((((bits >> 63) as u64) >> 1) as i64)
}

/// Index of the first smallest value (0 when empty; NaN is never smallest).
pub fn argmin(values: impl Iterator<Item = f64>) -> usize {
    values
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |best, (i, v)| if v < best.1 { (i, v) } else { best },
        )
        .0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_argmin() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&[]).is_nan());
        assert_eq!(upper_median(&mut [4.0, 1.0, 2.0, 3.0]), Some(3.0));
        assert_eq!(upper_median(&mut []), None);
        assert_eq!(mean(&[1.0, 2.0, 6.0]), 3.0);
        assert_eq!(argmin([2.0, f64::NAN, 1.0, 1.0].into_iter()), 2);
        assert_eq!(argmin(std::iter::empty()), 0);
    }

    /// The sort on integer keys gives `sort_unstable_by(f64::total_cmp)`'s result bit for bit, with
    /// both zeros, infinities, NaNs of both signs, subnormals, ties and the lengths at which the
    /// standard sort changes its method.
    #[test]
    fn the_sort_on_keys_is_the_total_order_sort() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let special = [
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::MIN_POSITIVE / 4.0,
            -f64::MIN_POSITIVE / 4.0,
            1.0,
            1.0,
        ];
        for len in [0, 1, 2, 3, 19, 20, 21, 33, 64, 300, 1000, 5000] {
            let v: Vec<f64> = (0..len)
                .map(|_| match rng.gen_range(0..4) {
                    0 => special[rng.gen_range(0..special.len())],
                    1 => f64::from_bits(rng.gen()),
                    _ => rng.gen_range(-3.0..3.0),
                })
                .collect();
            let mut expected = v.clone();
            expected.sort_unstable_by(f64::total_cmp);
            let mut got = v;
            sort_total(&mut got);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&expected), "{len} values");
        }
    }
}
