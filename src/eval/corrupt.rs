//! Evaluation data made harder, seeded: a simulated tracker that loses entries, tracker jumps that make
//! wrong tracks, the first and last frames as a two-view pair, and re-paired (wrong) matches.

use crate::eval::dataset::{Sequence, OUTLIER};
use nalgebra::Vector2;

/// The sequence seen through a seeded simulated tracker: each track is seen on one run of frames, of
/// length round(F (1 - u)) with u uniform in [0, 2 `missing`] (at least 2 frames), at a uniform start;
/// about `missing` of the entries go for `missing` <= 0.5. Missing entries become NaN and not visible.
pub fn tracked(seq: &Sequence, missing: f64, seed: u64) -> Sequence {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (frames, points) = (seq.frames.len(), seq.labels.len());
    let mut visible: Vec<Vec<bool>> = (0..frames)
        .map(|f| (0..points).map(|p| seq.is_visible(f, p)).collect())
        .collect();
    if frames >= 2 {
        for p in 0..points {
            let u: f64 = rng.gen::<f64>() * 2.0 * missing.clamp(0.0, 1.0);
            let len = ((frames as f64 * (1.0 - u)).round() as usize).clamp(2, frames);
            let start = rng.gen_range(0..=frames - len);
            for (f, row) in visible.iter_mut().enumerate() {
                if f < start || f >= start + len {
                    row[p] = false;
                }
            }
        }
    }
    let nan = nalgebra::Vector2::new(f64::NAN, f64::NAN);
    let frames_out = seq
        .frames
        .iter()
        .zip(&visible)
        .map(|(frame, seen)| {
            frame
                .iter()
                .zip(seen)
                .map(|(&x, &s)| if s { x } else { nan })
                .collect()
        })
        .collect();
    Sequence {
        frames: frames_out,
        visible: Some(visible),
        ..seq.clone()
    }
}

/// The fraction of entries missing over all the sequences' frames.
pub fn missing_fraction(sequences: &[Sequence]) -> f64 {
    let (gone, all) = sequences.iter().fold((0, 0), |(g, a), s| {
        let v = s
            .visible
            .as_ref()
            .map_or(0, |v| v.iter().flatten().filter(|&&b| !b).count());
        (g + v, a + s.frames.len() * s.labels.len())
    });
    gone as f64 / all.max(1) as f64
}

/// The two-view pair of a sequence: its first and last frames, cut to the tracks seen in both (all of
/// them for complete tracks), with `motions` the number of motions left among those tracks.
pub fn first_last_pair(seq: &Sequence) -> Sequence {
    let (Some(first), Some(last)) = (seq.frames.first(), seq.frames.last()) else {
        return seq.clone();
    };
    let seen = |p: &Vector2<f64>| p.iter().all(|v| v.is_finite());
    let keep: Vec<usize> = (0..seq.labels.len())
        .filter(|&j| seen(&first[j]) && seen(&last[j]))
        .collect();
    let labels: Vec<usize> = keep.iter().map(|&j| seq.labels[j]).collect();
    let mut distinct: Vec<usize> = labels.iter().copied().filter(|&l| l != OUTLIER).collect();
    distinct.sort_unstable();
    distinct.dedup();
    Sequence {
        name: seq.name.clone(),
        category: seq.category.clone(),
        motions: distinct.len(),
        frames: vec![
            keep.iter().map(|&j| first[j]).collect(),
            keep.iter().map(|&j| last[j]).collect(),
        ],
        visible: None,
        labels,
    }
}

/// The sequence with wrong matches between its first and last frames: `fraction` of the points
/// (chosen with a seeded RNG) have their last-frame positions re-paired among themselves (a cyclic
/// shift over a random order, so none keeps its own), and become [`OUTLIER`]s. The first and last
/// frames only (a two-view pair); `motions` keeps the true number of motions.
pub fn repaired(seq: &Sequence, fraction: f64, seed: u64) -> Sequence {
    use rand::{seq::SliceRandom, SeedableRng};
    let points = seq.labels.len();
    let chosen_count = ((points as f64 * fraction.clamp(0.0, 1.0)).round() as usize).min(points);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut order: Vec<usize> = (0..points).collect();
    order.shuffle(&mut rng);
    let chosen = &order[..chosen_count];
    let (Some(first), Some(last)) = (seq.frames.first(), seq.frames.last()) else {
        return seq.clone();
    };
    let mut moved = last.clone();
    let mut labels = seq.labels.clone();
    if chosen.len() >= 2 {
        for (k, &j) in chosen.iter().enumerate() {
            moved[j] = last[chosen[(k + 1) % chosen.len()]];
            labels[j] = OUTLIER;
        }
    }
    let visible = seq.visible.as_ref().and_then(|v| {
        let pair = vec![v[0].clone(), v[v.len() - 1].clone()];
        (!pair.iter().flatten().all(|&b| b)).then_some(pair)
    });
    Sequence {
        frames: vec![first.clone(), moved],
        visible,
        labels,
        ..seq.clone()
    }
}

/// The sequence with wrong trajectories, as a tracker that jumps to another feature makes them:
/// `fraction` of the tracks (seeded choice) follow their own point up to a uniform frame s in
/// 0..F-2, then the motion of another random track q (any motion), continuing from where they were:
/// x_p(f) = x_q(f) - x_q(s) + x_p(s) for f > s. They become [`OUTLIER`]s. The visibility mask is
/// kept; a track whose frames after s are not all seen in q, or that is not seen with q at s, is
/// left as it is.
pub fn switched(seq: &Sequence, fraction: f64, seed: u64) -> Sequence {
    use rand::{seq::SliceRandom, Rng, SeedableRng};
    let (frames, points) = (seq.frames.len(), seq.labels.len());
    let count = ((points as f64 * fraction.clamp(0.0, 1.0)).round() as usize).min(points);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut order: Vec<usize> = (0..points).collect();
    order.shuffle(&mut rng);
    let mut out = seq.clone();
    if frames < 2 || points < 2 {
        return out;
    }
    for &p in &order[..count] {
        let s = rng.gen_range(0..frames - 1);
        let mut q = rng.gen_range(0..points - 1);
        if q >= p {
            q += 1;
        }
        let followable = seq.is_visible(s, p)
            && seq.is_visible(s, q)
            && (s + 1..frames).all(|f| seq.is_visible(f, q) || !seq.is_visible(f, p));
        if !followable {
            continue;
        }
        for f in s + 1..frames {
            if seq.is_visible(f, p) {
                out.frames[f][p] = seq.frames[f][q] - seq.frames[s][q] + seq.frames[s][p];
            }
        }
        out.labels[p] = OUTLIER;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sequence(frames: usize, points: usize) -> Sequence {
        Sequence {
            name: "s".into(),
            category: String::new(),
            motions: 1,
            frames: (0..frames)
                .map(|f| {
                    (0..points)
                        .map(|p| nalgebra::Vector2::new(p as f64, f as f64))
                        .collect()
                })
                .collect(),
            visible: None,
            labels: vec![0; points],
        }
    }

    #[test]
    fn the_simulated_tracker_removes_about_the_asked_fraction_in_runs() {
        let seq = sequence(20, 500);
        for missing in [0.1, 0.3, 0.5] {
            let t = tracked(&seq, missing, 7);
            assert_eq!(t.visible, tracked(&seq, missing, 7).visible, "seeded");
            let visible = t.visible.clone().expect("a mask");
            let gone = visible.iter().flatten().filter(|&&v| !v).count() as f64 / 10_000.0;
            assert!((gone - missing).abs() < 0.05, "{missing}: {gone}");
            for p in 0..500 {
                let seen: Vec<usize> = (0..20).filter(|&f| visible[f][p]).collect();
                assert!(seen.len() >= 2, "track {p}");
                assert_eq!(seen.last().unwrap() - seen[0] + 1, seen.len(), "one run");
                assert!(seen.iter().all(|&f| t.frames[f][p] == seq.frames[f][p]));
                assert!((0..20)
                    .filter(|f| !seen.contains(f))
                    .all(|f| t.frames[f][p].x.is_nan()));
            }
        }
    }

    #[test]
    fn switched_tracks_jump_to_another_motion_continuously() {
        let mut seq = sequence(10, 200);
        for (f, frame) in seq.frames.iter_mut().enumerate() {
            for (p, x) in frame.iter_mut().enumerate() {
                x.y = (f * p) as f64;
            }
        }
        let t = switched(&seq, 0.25, 3);
        assert_eq!(t.frames, switched(&seq, 0.25, 3).frames, "seeded");
        let wrong: Vec<usize> = (0..200).filter(|&p| t.labels[p] == OUTLIER).collect();
        assert_eq!(wrong.len(), 50);
        for p in 0..200 {
            let changed: Vec<usize> = (0..10)
                .filter(|&f| t.frames[f][p] != seq.frames[f][p])
                .collect();
            if wrong.contains(&p) {
                // Its own point up to some frame s, then another track's (other) speed.
                let first = *changed.first().expect("the track changes");
                assert!(
                    first >= 1 && changed == (first..10).collect::<Vec<_>>(),
                    "{p}"
                );
            } else {
                assert!(changed.is_empty(), "{p}");
            }
        }
    }
}
