//! Admission by cost: before a request is solved, an upper estimate of its peak memory, from its
//! dimensions and options alone, is compared with the per-request budget ([`Limits::max_request_bytes`],
//! `--max-request-memory-mb`). A request over it is refused with 413 `too_costly`, and the message
//! names the dimension to reduce and the most of it that the budget allows. Work is bounded by the
//! compute deadline (504), not here: every loop that can run long checks it.
//!
//! The estimates are sums of terms linear in the request's dimensions, plus the P x P affinities of
//! the multi-frame segmenters (P is at most [`crate::multi_frame::MAX_POINTS`]): one on one thread,
//! and on more (`--threads-per-solve`) one per piece that can run at once ([`affinities_at_once`]).
//! The coefficients are
//! the peak resident memory of `multibody two-view|multi-frame` measured on requests at the limits
//! (BENCHMARKS.md, "Resource bounds"), rounded up by a fifth or more.

use super::multi_frame::MultiFrameRequest;
use super::two_view::TwoViewRequest;
use super::{ApiError, ErrorCode, Limits};
use crate::multi_frame::Method;
use crate::two_view::{self, Init, TwoViewOptions};

/// Multi-frame: bytes per frame x point of one candidate number of motions (the parsed request, the
/// normalised copies, W(lambda), the per-motion Sturm–Triggs matrices; measured about 200).
pub const MULTI_FRAME_BYTES_PER_FRAME_POINT: u64 = 240;
/// Multi-frame: bytes per frame x point for each further candidate n tried when `motions` is not
/// given (each candidate's factorisations are kept until n is chosen; measured about 60).
pub const MULTI_FRAME_BYTES_PER_FRAME_POINT_CANDIDATE: u64 = 80;
/// Multi-frame: bytes per frame and motion (cameras, fundamental matrices and their JSON; measured
/// about 780).
pub const MULTI_FRAME_BYTES_PER_FRAME_MOTION: u64 = 960;
/// Multi-frame: bytes per point pair and affinity held (a dense f64 P x P affinity of LSA or GPCA).
pub const MULTI_FRAME_BYTES_PER_POINT_PAIR: u64 = 8;
/// Multi-frame: bytes per point of `fused-lsa`'s preference affinity in one frame pair (256 f64
/// preferences, 256 drawn flags and a 128-row block of f64 products: 3.3 KiB, rounded up).
pub const MULTI_FRAME_BYTES_PER_POINT: u64 = 4096;
/// Multi-frame: bytes per point and squared motion of `fused-lsa`'s step 3, which holds LSA's local
/// subspaces under two sets of depths at once: two (4n)^2 f64 projectors per point.
pub const MULTI_FRAME_BYTES_PER_POINT_MOTION_SQUARED: u64 = 256;
/// Multi-frame SVG: bytes per frame x point of the picture (every trajectory is drawn).
pub const MULTI_FRAME_SVG_BYTES_PER_FRAME_POINT: u64 = 32;
/// Two views: bytes per correspondence (the parsed request, the solver's copies, neighbour lists,
/// refinement and the JSON answer; measured 200-330).
pub const TWO_VIEW_BYTES_PER_POINT: u64 = 512;
/// Two views: bytes per local-sample hypothesis (its F, and its polished F with its significance:
/// 168 bytes, rounded up). Hypotheses are scored on at most `sampling::SCORE_POINTS` correspondences
/// and the joint selection holds at most 256 of them, so no N x H matrix is held: the selection's
/// 2 MiB are part of FIXED_BYTES.
pub const TWO_VIEW_BYTES_PER_HYPOTHESIS: u64 = 256;
/// Two-view SVG: bytes per correspondence of the picture.
pub const TWO_VIEW_SVG_BYTES_PER_POINT: u64 = 256;
/// Bytes any solve needs besides the terms above (workspaces of fixed size).
pub const FIXED_BYTES: u64 = 8 << 20;

/// Bytes in a mebibyte.
const MIB: u64 = 1 << 20;

/// The affinities of a multi-frame solve: how many are held at once ([`affinities_at_once`]) and of
/// how many tracks (all of them, or `fused-lsa`'s sample above its size:
/// [`crate::multi_frame::tracks_clustered`]).
#[derive(Debug, Clone, Copy)]
pub struct Affinities {
    /// P x P affinities held at once.
    pub held: usize,
    /// The tracks whose affinities are built, as a function of all the tracks.
    pub tracks: fn(usize) -> usize,
}

impl Affinities {
    /// `held` affinities of all the tracks.
    pub fn of_all(held: usize) -> Self {
        Self {
            held,
            tracks: std::convert::identity,
        }
    }
}

/// The estimated peak memory (bytes) of a multi-frame solve of `frames` x `points` with `motions`
/// motions in the answer, `candidates` numbers of motions tried (1 when `motions` is given) and
/// `affinities` held at once, whose body has `body_bytes` bytes, answered as SVG when `svg`.
pub fn multi_frame_bytes(
    frames: usize,
    points: usize,
    motions: usize,
    candidates: usize,
    affinities: Affinities,
    body_bytes: usize,
    svg: bool,
) -> u64 {
    let (f, p) = (frames as u64, points as u64);
    // What the fused affinity's tracks hold: their preferences, step 3's projectors, the P x P.
    let clustered = (affinities.tracks)(points) as u64;
    let per_frame_point = MULTI_FRAME_BYTES_PER_FRAME_POINT
        + MULTI_FRAME_BYTES_PER_FRAME_POINT_CANDIDATE * (candidates as u64).saturating_sub(1)
        + if svg {
            MULTI_FRAME_SVG_BYTES_PER_FRAME_POINT
        } else {
            0
        };
    // Every candidate's per-motion cameras are kept until n is chosen: 1 + 2 + ... + candidates.
    let camera_sets = if candidates > 1 {
        (candidates * (candidates + 1) / 2) as u64
    } else {
        motions as u64
    };
    FIXED_BYTES
        .saturating_add(body_bytes as u64)
        .saturating_add(per_frame_point.saturating_mul(f.saturating_mul(p)))
        .saturating_add(
            MULTI_FRAME_BYTES_PER_FRAME_MOTION.saturating_mul(f.saturating_mul(camera_sets)),
        )
        .saturating_add(MULTI_FRAME_BYTES_PER_POINT.saturating_mul(clustered))
        .saturating_add(
            MULTI_FRAME_BYTES_PER_POINT_MOTION_SQUARED
                .saturating_mul(clustered.saturating_mul((motions as u64).saturating_pow(2))),
        )
        .saturating_add(
            MULTI_FRAME_BYTES_PER_POINT_PAIR
                .saturating_mul(clustered.saturating_mul(clustered))
                .saturating_mul(affinities.held as u64),
        )
}

/// The P x P affinities a multi-frame solve can hold at once on `threads` threads: one on one
/// thread (its pieces run in turn, each affinity dropped before the next is made); on more, one per
/// piece that can run at the same time, whatever the number of threads (a thread waiting inside
/// one piece can take up another): each of the `candidates` numbers of motions when n is estimated,
/// and `fused-lsa`'s step 2 and two-view evidence when n >= 2 is given.
pub fn affinities_at_once(threads: usize, candidates: usize, fused_given: bool) -> usize {
    match (threads, candidates) {
        (0 | 1, _) => 1,
        (_, 1) if fused_given => 2,
        (_, c) => c.max(1),
    }
}

/// The estimated peak memory (bytes) of a two-view solve of `points` correspondences with at most
/// `hypotheses` local-sample hypotheses (0 for the closed-form start alone; the solver makes at most
/// one per point), whose body has `body_bytes` bytes, answered as SVG when `svg`.
pub fn two_view_bytes(points: usize, hypotheses: usize, body_bytes: usize, svg: bool) -> u64 {
    let n = points as u64;
    let hypotheses = hypotheses.min(points);
    let per_point = TWO_VIEW_BYTES_PER_POINT + if svg { TWO_VIEW_SVG_BYTES_PER_POINT } else { 0 };
    FIXED_BYTES
        .saturating_add(body_bytes as u64)
        .saturating_add(per_point.saturating_mul(n))
        .saturating_add(TWO_VIEW_BYTES_PER_HYPOTHESIS.saturating_mul(hypotheses as u64))
}

/// Admit a multi-frame request (its body `body_bytes` long, answered as SVG when `svg`) or refuse
/// it: first as validation would (an invalid request gets the same error as without a budget), then
/// with `too_costly`, naming the frames or the points to reduce.
pub fn admit_multi_frame(
    request: &MultiFrameRequest,
    body_bytes: usize,
    svg: bool,
    limits: &Limits,
) -> Result<(), ApiError> {
    request.validate(limits)?;
    let frames = request.frames.len();
    let points = request.frames.first().map_or(0, Vec::len);
    let (motions, candidates) = match request.motions {
        Some(n) => (n, 1),
        None => {
            let max = request
                .options
                .max_motions
                .unwrap_or(crate::labels::DEFAULT_MAX_MOTIONS);
            (max, max)
        }
    };
    let method = request.method.map_or_else(Method::default, Into::into);
    let fused_given = method == Method::FusedLsa && request.motions.is_some_and(|n| n >= 2);
    let held = affinities_at_once(limits.threads_per_solve, candidates, fused_given);
    let affinities = Affinities {
        held,
        tracks: if method == Method::FusedLsa {
            crate::multi_frame::tracks_clustered
        } else {
            std::convert::identity
        },
    };
    let cost = |f: usize, p: usize| {
        multi_frame_bytes(f, p, motions, candidates, affinities, body_bytes, svg)
    };
    let budget = limits.max_request_bytes;
    let estimate = cost(frames, points);
    if estimate <= budget {
        return Ok(());
    }
    let hint = if request.motions.is_none() && candidates > 1 {
        " (or give `motions`: estimating it tries several)"
    } else {
        ""
    };
    let reduce = match largest_fitting(frames, |f| cost(f, points) <= budget) {
        Some(f) if f >= 2 => {
            format!("reduce the frames: at most {f} frames of {points} points fit{hint}")
        }
        _ => {
            let p = largest_fitting(points, |p| cost(frames, p) <= budget).unwrap_or(0);
            format!("reduce the points: at most {p} trajectories over {frames} frames fit{hint}")
        }
    };
    Err(too_costly(estimate, budget, &reduce))
}

/// Admit a two-view request (its body `body_bytes` long, answered as SVG when `svg`) or refuse it:
/// first as validation would, then with `too_costly`, naming `options.max_hypotheses` or the points
/// to reduce.
pub fn admit_two_view(
    request: &TwoViewRequest,
    body_bytes: usize,
    svg: bool,
    limits: &Limits,
) -> Result<(), ApiError> {
    request.validate(limits)?;
    let points = request.x1.len();
    let init = request
        .options
        .init
        .map_or(TwoViewOptions::default().init, Into::into);
    let hypotheses = match init {
        Init::Algebraic => 0,
        Init::Sampling | Init::Auto => request
            .options
            .max_hypotheses
            .unwrap_or(two_view::DEFAULT_MAX_HYPOTHESES),
    };
    let budget = limits.max_request_bytes;
    let estimate = two_view_bytes(points, hypotheses, body_bytes, svg);
    if estimate <= budget {
        return Ok(());
    }
    let fit_h = largest_fitting(hypotheses, |h| {
        two_view_bytes(points, h, body_bytes, svg) <= budget
    });
    let reduce = match fit_h {
        Some(h) if h >= 1 => {
            format!("reduce options.max_hypotheses: at most {h} fit with {points} points")
        }
        _ => {
            let n = largest_fitting(points, |n| {
                two_view_bytes(n, hypotheses, body_bytes, svg) <= budget
            })
            .unwrap_or(0);
            format!("reduce the points: at most {n} fit with {hypotheses} hypotheses")
        }
    };
    Err(too_costly(estimate, budget, &reduce))
}

/// The largest v in 0..=max with `fits(v)` (which must be monotone: true up to some v, then false),
/// by bisection; None when not even 0 fits.
fn largest_fitting(max: usize, fits: impl Fn(usize) -> bool) -> Option<usize> {
    if !fits(0) {
        return None;
    }
    let (mut lo, mut hi) = (0, max);
    while lo < hi {
        let mid = lo + (hi - lo).div_ceil(2);
        if fits(mid) {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    Some(lo)
}

fn too_costly(estimate: u64, budget: u64, reduce: &str) -> ApiError {
    ApiError::new(
        ErrorCode::TooCostly,
        format!(
            "this request needs about {} MiB, over the per-request memory budget of {} MiB: {reduce}",
            estimate.div_ceil(MIB),
            budget / MIB
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits(mib: u64) -> Limits {
        Limits {
            max_request_bytes: mib * MIB,
            ..Limits::default()
        }
    }

    fn multi_frame(frames: usize, points: usize, motions: Option<usize>) -> MultiFrameRequest {
        let mut request = serde_json::json!({"frames": vec![vec![[0.0, 0.0]; points]; frames]});
        if let Some(n) = motions {
            request["motions"] = n.into();
        }
        serde_json::from_value(request).expect("a request")
    }

    #[test]
    fn the_estimates_grow_linearly_but_for_the_affinity() {
        let base = multi_frame_bytes(20, 100, 2, 1, Affinities::of_all(1), 0, false);
        let double_frames = multi_frame_bytes(40, 100, 2, 1, Affinities::of_all(1), 0, false);
        assert_eq!(
            double_frames - base,
            20 * 100 * MULTI_FRAME_BYTES_PER_FRAME_POINT
                + 20 * 2 * MULTI_FRAME_BYTES_PER_FRAME_MOTION
        );
        assert_eq!(
            two_view_bytes(2000, 64, 0, false) - two_view_bytes(1000, 64, 0, false),
            1000 * TWO_VIEW_BYTES_PER_POINT
        );
        // One hypothesis per point at most.
        assert_eq!(
            two_view_bytes(3000, 10_000, 0, false),
            two_view_bytes(3000, 3000, 0, false)
        );
        assert!(
            multi_frame_bytes(
                usize::MAX,
                usize::MAX,
                5,
                5,
                Affinities::of_all(5),
                usize::MAX,
                true
            ) == u64::MAX
        );
    }

    #[test]
    fn over_budget_requests_name_the_dimension_to_reduce_and_what_fits() {
        // 20 000 frames of 100 points, 2 motions given: about 570 MiB, over 256 MiB.
        let long = multi_frame(20_000, 100, Some(2));
        let e = admit_multi_frame(&long, 0, false, &limits(256)).unwrap_err();
        assert_eq!(e.code, ErrorCode::TooCostly);
        assert!(
            e.message.contains("reduce the frames: at most "),
            "{}",
            e.message
        );
        let fit: usize = e
            .message
            .split("at most ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(multi_frame_bytes(fit, 100, 2, 1, Affinities::of_all(1), 0, false) <= 256 * MIB);
        assert!(multi_frame_bytes(fit + 1, 100, 2, 1, Affinities::of_all(1), 0, false) > 256 * MIB);
        assert!(admit_multi_frame(&long, 0, false, &limits(1024)).is_ok());
        // 5000 points over 20 frames with a method that clusters all of them: the affinity alone is
        // 8 * 25e6 bytes, within 256 MiB...
        let mut lsa = multi_frame(20, 5000, Some(2));
        lsa.method = Some(serde_json::from_value(serde_json::json!("seginit-lsa")).unwrap());
        assert!(admit_multi_frame(&lsa, 0, false, &limits(256)).is_ok());
        // ...but not within 128 MiB, whatever the frames: reduce the points.
        let e = admit_multi_frame(&lsa, 0, false, &limits(128)).unwrap_err();
        assert!(
            e.message.contains("reduce the points: at most "),
            "{}",
            e.message
        );
        // `fused-lsa` (the default) clusters a sample of 1000 of them: within 64 MiB.
        let fused = multi_frame(20, 5000, Some(2));
        assert!(admit_multi_frame(&fused, 0, false, &limits(64)).is_ok());
        assert_eq!(crate::multi_frame::tracks_clustered(5000), 1000);
        // Estimating n says so.
        let e =
            admit_multi_frame(&multi_frame(20_000, 100, None), 0, false, &limits(256)).unwrap_err();
        assert!(e.message.contains("give `motions`"), "{}", e.message);
    }

    #[test]
    fn more_threads_per_solve_count_the_affinities_held_at_once() {
        assert_eq!(affinities_at_once(1, 5, false), 1);
        assert_eq!(affinities_at_once(1, 1, true), 1);
        assert_eq!(affinities_at_once(2, 1, true), 2);
        assert_eq!(affinities_at_once(4, 1, false), 1);
        assert_eq!(affinities_at_once(2, 5, false), 5);
        // 20 x 2000 with 2 motions given (`fused-lsa`, the default; all of them clustered): one
        // 32 MB affinity fits in 64 MiB on one thread, two do not on two threads.
        let request = multi_frame(20, 2000, Some(2));
        let threads = |t: usize| Limits {
            threads_per_solve: t,
            ..limits(64)
        };
        assert!(admit_multi_frame(&request, 0, false, &threads(1)).is_ok());
        let e = admit_multi_frame(&request, 0, false, &threads(2)).unwrap_err();
        assert!(
            e.message.contains("reduce the points: at most "),
            "{}",
            e.message
        );
        // Another method holds one affinity at a time with n given.
        let mut lsa = request;
        lsa.method = Some(serde_json::from_value(serde_json::json!("seginit-lsa")).unwrap());
        assert!(admit_multi_frame(&lsa, 0, false, &threads(2)).is_ok());
    }

    #[test]
    fn two_view_hypotheses_are_capped_by_the_budget() {
        let request = |points: usize, hypotheses: Option<usize>, init: &str| -> TwoViewRequest {
            let mut options = serde_json::json!({"init": init});
            if let Some(h) = hypotheses {
                options["max_hypotheses"] = h.into();
            }
            serde_json::from_value(serde_json::json!({
                "x1": vec![[0.0, 0.0]; points],
                "x2": vec![[0.0, 0.0]; points],
                "options": options,
            }))
            .expect("a request")
        };
        let l = limits(256);
        assert!(admit_two_view(&request(100_000, None, "auto"), 0, false, &l).is_ok());
        // No N x H matrix: the most hypotheses fit with 20 000 points...
        assert!(admit_two_view(&request(20_000, Some(10_000), "auto"), 0, false, &l).is_ok());
        // ...but a small budget caps them (at most one per point): 8 MiB fixed, 1 MB of points, 0.5 MB.
        let e =
            admit_two_view(&request(2000, Some(10_000), "auto"), 0, false, &limits(9)).unwrap_err();
        assert_eq!(e.code, ErrorCode::TooCostly);
        assert!(
            e.message.contains("reduce options.max_hypotheses"),
            "{}",
            e.message
        );
        // The closed-form start alone needs no hypotheses.
        assert!(admit_two_view(
            &request(2000, Some(10_000), "algebraic"),
            0,
            false,
            &limits(10)
        )
        .is_ok());
        let e =
            admit_two_view(&request(100_000, Some(1), "auto"), 0, false, &limits(32)).unwrap_err();
        assert!(
            e.message.contains("reduce the points: at most "),
            "{}",
            e.message
        );
    }

    #[test]
    fn bisection_finds_the_largest_fitting_value() {
        assert_eq!(largest_fitting(100, |v| v <= 37), Some(37));
        assert_eq!(largest_fitting(100, |v| v <= 1000), Some(100));
        assert_eq!(largest_fitting(100, |_| false), None);
        assert_eq!(largest_fitting(0, |_| true), Some(0));
    }
}
