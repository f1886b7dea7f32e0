//! A first fill of the missing entries of trajectories from the motion of their image neighbours: a
//! track unseen in frame f but known in the adjacent frame g (f = g + 1 in a forward sweep, g - 1 in a
//! backward one) moves from g to f by the median displacement of its [`NEIGHBOURS`] nearest tracks (in
//! frame g) that are observed in both frames. Forward then backward, so every track seen somewhere is
//! filled everywhere; observed entries are unchanged. Nearby points mostly share a motion, so the fill
//! is right away from motion boundaries, where `fused.rs` does not rely on it alone: its pairwise and
//! preference affinities read only the observed entries.
//!
//! Work: O(F P^2) for the neighbour searches; the deadline is checked between frames.

use crate::deadline::{Deadline, DeadlineExceeded};
use nalgebra::Vector2;

/// Nearest tracks whose displacement is taken (their median, so a minority of another motion is
/// outvoted).
pub const NEIGHBOURS: usize = 8;

/// Every entry of `frames[f][p]` (None: not seen) filled; a frame with no track seen in it and its
/// neighbour leaves the tracks unmoved across it. Tracks need at least one observed entry.
pub fn fill(
    frames: &[Vec<Option<Vector2<f64>>>],
    deadline: &Deadline,
) -> Result<Vec<Vec<Vector2<f64>>>, DeadlineExceeded> {
    let count = frames.len();
    let mut known: Vec<Vec<Option<Vector2<f64>>>> = frames.to_vec();
    for f in 1..count {
        deadline.check()?;
        step(frames, &mut known, f - 1, f);
    }
    for f in (0..count.saturating_sub(1)).rev() {
        deadline.check()?;
        step(frames, &mut known, f + 1, f);
    }
    Ok(known
        .into_iter()
        .map(|frame| {
            frame
                .into_iter()
                .map(|x| x.unwrap_or_else(|| Vector2::new(f64::NAN, f64::NAN)))
                .collect()
        })
        .collect())
}

/// Fill the entries of frame `to` that are missing there but known in frame `from`.
fn step(
    observed: &[Vec<Option<Vector2<f64>>>],
    known: &mut [Vec<Option<Vector2<f64>>>],
    from: usize,
    to: usize,
) {
    let anchors: Vec<(Vector2<f64>, Vector2<f64>)> = observed[from]
        .iter()
        .zip(&observed[to])
        .filter_map(|(a, b)| a.zip(*b))
        .map(|(a, b)| (a, b - a))
        .collect();
    for p in 0..known[to].len() {
        if known[to][p].is_some() {
            continue;
        }
        if let Some(x) = known[from][p] {
            known[to][p] = Some(x + median_displacement(&anchors, &x));
        }
    }
}

/// The component-wise median displacement of the [`NEIGHBOURS`] anchors nearest to `x` (zero when
/// there are none).
fn median_displacement(anchors: &[(Vector2<f64>, Vector2<f64>)], x: &Vector2<f64>) -> Vector2<f64> {
    if anchors.is_empty() {
        return Vector2::zeros();
    }
    let mut by_distance: Vec<(f64, Vector2<f64>)> = anchors
        .iter()
        .map(|(a, d)| ((a - x).norm_squared(), *d))
        .collect();
    let k = NEIGHBOURS.min(by_distance.len());
    if k < by_distance.len() {
        by_distance.select_nth_unstable_by(k, |a, b| a.0.total_cmp(&b.0));
        by_distance.truncate(k);
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let m = v.len() / 2;
        if v.len() % 2 == 1 {
            v[m]
        } else {
            0.5 * (v[m - 1] + v[m])
        }
    };
    Vector2::new(
        median(by_distance.iter().map(|(_, d)| d.x).collect()),
        median(by_distance.iter().map(|(_, d)| d.y).collect()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_track_moves_with_its_neighbours_and_observed_entries_stay() {
        // A 5 x 5 grid translating by (2, -1) per frame, and one far group moving by (-3, 0); track 0
        // (a grid point) is seen in frame 1 only.
        let grid: Vec<Vector2<f64>> = (0..25)
            .map(|i| Vector2::new((i % 5) as f64, (i / 5) as f64))
            .collect();
        let far: Vec<Vector2<f64>> = (0..9)
            .map(|i| Vector2::new(100.0 + (i % 3) as f64, (i / 3) as f64))
            .collect();
        let frames: Vec<Vec<Option<Vector2<f64>>>> = (0..3)
            .map(|f| {
                let t = f as f64;
                grid.iter()
                    .map(|x| x + Vector2::new(2.0, -1.0) * t)
                    .chain(far.iter().map(|x| x + Vector2::new(-3.0, 0.0) * t))
                    .enumerate()
                    .map(|(p, x)| (p != 0 || f == 1).then_some(x))
                    .collect()
            })
            .collect();
        let filled = fill(&frames, &Deadline::none()).unwrap();
        for f in 0..3 {
            let expected = grid[0] + Vector2::new(2.0, -1.0) * f as f64;
            assert!((filled[f][0] - expected).norm() < 1e-12, "frame {f}");
            for p in 1..34 {
                assert_eq!(Some(filled[f][p]), frames[f][p]);
            }
        }
        let past = Deadline::after(std::time::Duration::ZERO);
        assert_eq!(fill(&frames, &past), Err(DeadlineExceeded));
    }
}
