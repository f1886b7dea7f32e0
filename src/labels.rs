//! Motion labels, shared by both solvers, the api, synth and eval: the cap on motions, canonical
//! numbering, grouping, and the contract's signed labels (-1: outlier).

/// Most motions either solver accepts (the two-view closed form of 5 motions already needs
/// M_5^2 - 1 = 440 points).
pub const MAX_MOTIONS: usize = 5;

/// Default cap on the number of motions tried when it is not given.
pub const DEFAULT_MAX_MOTIONS: usize = 4;

/// The contract's labels: `labels[j]`, or -1 where `outliers[j]`.
pub fn signed(labels: &[usize], outliers: &[bool]) -> Vec<i64> {
    labels
        .iter()
        .zip(outliers)
        .map(|(&l, &out)| if out { -1 } else { l as i64 })
        .collect()
}

/// The distinct labels in order of first appearance, then the labels below `n` that never appear,
/// ascending: `order[new] = old`.
pub fn first_appearance(labels: impl IntoIterator<Item = usize>, n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = Vec::with_capacity(n);
    for l in labels {
        if !order.contains(&l) {
            order.push(l);
        }
    }
    let unseen: Vec<usize> = (0..n).filter(|i| !order.contains(i)).collect();
    order.extend(unseen);
    order
}

/// Renumber labels by first appearance (point 0 gets label 0), so equal partitions compare equal.
pub fn canonical(labels: &[usize]) -> Vec<usize> {
    let order = first_appearance(labels.iter().copied(), 0);
    labels
        .iter()
        .map(|l| order.iter().position(|o| o == l).unwrap_or(0))
        .collect()
}

/// Indices of the points of each label 0..n-1 (labels >= n are ignored).
pub fn groups(labels: &[usize], n: usize) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); n];
    for (p, &l) in labels.iter().enumerate() {
        if let Some(g) = out.get_mut(l) {
            g.push(p);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_numbers_by_first_appearance() {
        assert_eq!(canonical(&[2, 2, 0, 1, 0]), vec![0, 0, 1, 2, 1]);
        assert_eq!(first_appearance([2, 2, 0], 4), vec![2, 0, 1, 3]);
        assert_eq!(groups(&[1, 0, 1], 2), vec![vec![1], vec![0, 2]]);
        assert_eq!(signed(&[0, 1, 1], &[false, true, false]), vec![0, -1, 1]);
    }
}
