//! Label bookkeeping shared by the segmenters: canonical numbering and grouping.

/// Renumber labels by first appearance (point 0 gets label 0), so equal partitions compare equal.
pub fn canonical(labels: &[usize]) -> Vec<usize> {
    let mut map: Vec<(usize, usize)> = Vec::new();
    labels
        .iter()
        .map(|&l| match map.iter().find(|(from, _)| *from == l) {
            Some(&(_, to)) => to,
            None => {
                let to = map.len();
                map.push((l, to));
                to
            }
        })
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
        assert_eq!(groups(&[1, 0, 1], 2), vec![vec![1], vec![0, 2]]);
    }
}
