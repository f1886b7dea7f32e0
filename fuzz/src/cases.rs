//! What the fuzz targets run. Included by path from `tests/fuzz_regressions.rs` (next to
//! `invariants.rs`), so it may only use crates both builds have: multibody, arbitrary, nalgebra,
//! serde_json.

use crate::invariants::{check_error, check_multi_frame, check_two_view};
use arbitrary::{Arbitrary, Unstructured};
use multibody::api::multi_frame::{
    MethodDto, MultiFrameRequest, MultiFrameRequestOptions, MultiFrameResponse,
};
use multibody::api::two_view::{
    InitDto, Intrinsics, TransferDto, TwoViewRequest, TwoViewRequestOptions, TwoViewResponse,
};
use multibody::api::Limits;
use multibody::deadline::Deadline;
use multibody::synth::{MultiFrameScene, MultiFrameSpec, Scene, SceneSpec};
use multibody::{multi_frame, two_view};
use std::time::{Duration, Instant};

/// The compute budget of every fuzzed solve.
const BUDGET: Duration = Duration::from_millis(1000);
/// How far past its budget a solve may run, in CPU time of its thread, before that counts as a
/// deadline the solver does not check often enough. CPU time, not wall-clock: a loaded machine
/// stretches a solve's wall-clock time, not its work (the solver runs on the calling thread), so a
/// shared CI machine cannot break the bound; on a loaded machine the deadline (wall-clock) simply
/// stops the solve after less work.
const GRACE: Duration = Duration::from_millis(4000);
/// Wall-clock time only a hang exceeds (e.g. a solve blocked without using the CPU): the bound
/// where the thread's CPU time cannot be read, and the fallback against a blocked solve.
const HANG: Duration = Duration::from_secs(120);

/// Arbitrary bytes as the body of `/v1/two-view` and of `/v1/multi-frame` (through the api's `run`).
pub fn body(data: &[u8]) {
    let start = Clock::start();
    let result = multibody::api::two_view::run(data, &Limits::default(), Deadline::after(BUDGET));
    check_time(start, "two-view body");
    match result {
        Ok(r) => {
            let request: TwoViewRequest =
                serde_json::from_slice(data).expect("a solved body parses");
            check_two_view(&r, request.x1.len());
        }
        Err(e) => check_error(&e),
    }
    let start = Clock::start();
    let result =
        multibody::api::multi_frame::run(data, &Limits::default(), Deadline::after(BUDGET));
    check_time(start, "multi-frame body");
    match result {
        Ok(r) => {
            let request: MultiFrameRequest =
                serde_json::from_slice(data).expect("a solved body parses");
            check_multi_frame(&r, request.frames[0].len());
        }
        Err(e) => check_error(&e),
    }
}

/// A structured request built from `data`, validated and solved (data that does not decode to a
/// case is skipped: the fuzzer's business; a saved input must decode, see [`decodes`]).
pub fn solve(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(case) = Case::arbitrary(&mut u) else {
        return;
    };
    match case {
        Case::TwoView(c) => solve_two_view(&c.request()),
        Case::MultiFrame(c) => solve_multi_frame(&c.request()),
    }
}

fn solve_two_view(request: &TwoViewRequest) {
    let (input, mut options) = match request.validate(&Limits::default()) {
        Ok(v) => v,
        Err(e) => return check_error(&e),
    };
    options.deadline = Deadline::after(BUDGET);
    let start = Clock::start();
    let result = two_view::solve(&input, &options);
    check_time(start, "two-view solve");
    match result {
        Ok(s) => check_two_view(&TwoViewResponse::from_solution(&s, 0.0), input.x1.len()),
        Err(e) => check_error(&e.into()),
    }
}

fn solve_multi_frame(request: &MultiFrameRequest) {
    let (input, mut options) = match request.validate(&Limits::default()) {
        Ok(v) => v,
        Err(e) => return check_error(&e),
    };
    options.deadline = Deadline::after(BUDGET);
    let start = Clock::start();
    let result = multi_frame::solve_tracks(&input, &options);
    check_time(start, "multi-frame solve");
    match result {
        Ok(s) => check_multi_frame(
            &MultiFrameResponse::from_solution(&s, 0.0),
            input.frames[0].len(),
        ),
        Err(e) => check_error(&e.into()),
    }
}

/// When a solve started: the wall clock and its thread's CPU time.
struct Clock {
    wall: Instant,
    cpu: Option<Duration>,
}

impl Clock {
    fn start() -> Clock {
        Clock {
            wall: Instant::now(),
            cpu: thread_cpu(),
        }
    }
}

/// The CPU time the calling thread has used: on Linux the first field of
/// `/proc/thread-self/schedstat` (nanoseconds on the CPU; unreadable there is a failure, not a
/// skipped check), elsewhere none.
fn thread_cpu() -> Option<Duration> {
    if !cfg!(target_os = "linux") {
        return None;
    }
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat")
        .expect("/proc/thread-self/schedstat (the thread's CPU time)");
    let nanos = stat
        .split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .expect("nanoseconds on the CPU");
    Some(Duration::from_nanos(nanos))
}

/// The solve since `start` used less than its budget and grace of CPU, and did not hang.
fn check_time(start: Clock, what: &str) {
    let wall = start.wall.elapsed();
    assert!(
        wall < HANG,
        "{what} took {wall:?} (wall-clock) with a deadline of {BUDGET:?}"
    );
    if let (Some(before), Some(now)) = (start.cpu, thread_cpu()) {
        let cpu = now - before;
        assert!(
            cpu < BUDGET + GRACE,
            "{what} used {cpu:?} of CPU ({wall:?} wall-clock) with a deadline of {BUDGET:?}"
        );
    }
}

/// One fuzzed request.
#[derive(Debug, Arbitrary)]
enum Case {
    TwoView(TwoViewCase),
    MultiFrame(MultiFrameCase),
}

/// A coordinate: small integers, pixels, any magnitude 1e-300..1e300, raw bits, or a special value.
#[derive(Debug, Clone, Copy, Arbitrary)]
enum Coord {
    Int(i16),
    Pixel(u16),
    Scaled(i32, i16),
    Bits(u64),
    Special(u8),
}

impl Coord {
    fn value(self) -> f64 {
        match self {
            Coord::Int(i) => f64::from(i),
            Coord::Pixel(p) => f64::from(p) / f64::from(u16::MAX) * 640.0,
            Coord::Scaled(m, e) => {
                f64::from(m) / f64::from(i32::MAX) * 10f64.powi(i32::from(e % 301))
            }
            Coord::Bits(b) => f64::from_bits(b),
            Coord::Special(s) => [
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                0.0,
                -0.0,
                f64::MIN_POSITIVE,
                5e-324,
                f64::MAX,
            ][usize::from(s % 8)],
        }
    }
}

/// Where the points come from before the edits.
#[derive(Debug, Arbitrary)]
enum Base {
    /// Points given directly.
    Raw(Vec<[Coord; 2]>),
    /// A synthetic scene: motions 1..=3, points per motion 1..=80, noise 0..=2.55 px.
    Scene {
        motions: u8,
        per_motion: u8,
        noise: u8,
        seed: u64,
    },
}

/// What is done to every point after the edits.
#[derive(Debug, Clone, Copy, Arbitrary)]
enum Transform {
    None,
    /// Scale by 10^e, e in -300..=300.
    Scale(i16),
    /// Shift by a coordinate.
    Shift(Coord),
    /// Project onto the line y = a x + b (collinear).
    Collinear(Coord, Coord),
    /// Every point the same.
    Constant,
    /// The whole set repeated 1..=4 more times.
    Duplicate(u8),
    /// Rounded to whole pixels.
    Round,
}

impl Transform {
    fn apply(self, points: &mut Vec<[f64; 2]>) {
        match self {
            Transform::None => {}
            Transform::Scale(e) => {
                let s = 10f64.powi(i32::from(e % 301));
                points.iter_mut().for_each(|p| *p = [p[0] * s, p[1] * s]);
            }
            Transform::Shift(d) => points
                .iter_mut()
                .for_each(|p| *p = [p[0] + d.value(), p[1] + d.value()]),
            Transform::Collinear(a, b) => points
                .iter_mut()
                .for_each(|p| p[1] = a.value() * p[0] + b.value()),
            Transform::Constant => {
                let first = points.first().copied().unwrap_or([0.0, 0.0]);
                points.iter_mut().for_each(|p| *p = first);
            }
            Transform::Duplicate(k) => {
                let once = points.clone();
                (0..=k % 4).for_each(|_| points.extend_from_slice(&once));
            }
            Transform::Round => points
                .iter_mut()
                .for_each(|p| *p = [p[0].round(), p[1].round()]),
        }
    }
}

/// A two-view request: base points in both views, a few overwritten, each view transformed.
#[derive(Debug, Arbitrary)]
struct TwoViewCase {
    base: Base,
    other_view: Vec<[Coord; 2]>,
    edits: Vec<(u16, bool, [Coord; 2])>,
    transforms: [Transform; 2],
    motions: Option<u8>,
    max_motions: Option<u8>,
    factorization: bool,
    init: u8,
    max_hypotheses: Option<u16>,
    smoothing: Option<Coord>,
    refine: bool,
    outlier_threshold_px: Option<Coord>,
    focal: Option<[Coord; 2]>,
    seed: u64,
}

impl TwoViewCase {
    fn request(&self) -> TwoViewRequest {
        let (mut x1, mut x2) = match &self.base {
            Base::Raw(points) => {
                let x1: Vec<[f64; 2]> = points.iter().map(|p| p.map(Coord::value)).collect();
                let x2 = (0..x1.len())
                    .map(|i| {
                        self.other_view
                            .get(i)
                            .map_or(x1[i], |p| p.map(Coord::value))
                    })
                    .collect();
                (x1, x2)
            }
            Base::Scene {
                motions,
                per_motion,
                noise,
                seed,
            } => {
                let s = Scene::generate(&SceneSpec {
                    motions: usize::from(motions % 3) + 1,
                    points_per_motion: usize::from(per_motion % 80) + 1,
                    noise_px: f64::from(*noise) / 100.0,
                    seed: *seed,
                    ..SceneSpec::default()
                });
                (
                    s.x1.iter().map(|p| [p.x, p.y]).collect(),
                    s.x2.iter().map(|p| [p.x, p.y]).collect(),
                )
            }
        };
        for &(i, second, p) in &self.edits {
            let view = if second { &mut x2 } else { &mut x1 };
            if let Some(slot) = view.get_mut(usize::from(i)) {
                *slot = p.map(Coord::value);
            }
        }
        self.transforms[0].apply(&mut x1);
        self.transforms[1].apply(&mut x2);
        let k = |f: f64| [[f, 0.0, 320.0], [0.0, f, 240.0], [0.0, 0.0, 1.0]];
        TwoViewRequest {
            x1,
            x2,
            motions: self.motions.map(usize::from),
            options: TwoViewRequestOptions {
                max_motions: self.max_motions.map(usize::from),
                transfer: Some(if self.factorization {
                    TransferDto::Factorization
                } else {
                    TransferDto::Derivative
                }),
                seed: Some(self.seed),
                init: Some(
                    [InitDto::Algebraic, InitDto::Sampling, InitDto::Auto]
                        [usize::from(self.init % 3)],
                ),
                max_hypotheses: self.max_hypotheses.map(usize::from),
                smoothing: self.smoothing.map(Coord::value),
                refine: Some(self.refine),
                outlier_threshold_px: self.outlier_threshold_px.map(Coord::value),
                // Not drawn (a new field would reinterpret the saved inputs): the default.
                reject_outliers: None,
                motion_model: None,
            },
            intrinsics: self.focal.map(|[f1, f2]| Intrinsics {
                k1: k(f1.value()),
                k2: k(f2.value()),
            }),
            // Pictures only: not drawn by the fuzzer (adding fields would reinterpret the saved inputs).
            image_sizes: None,
        }
    }
}

/// A multi-frame request: base trajectories, a few points overwritten, every frame transformed alike.
#[derive(Debug, Arbitrary)]
struct MultiFrameCase {
    base: Base,
    frames: u8,
    edits: Vec<(u8, u16, [Coord; 2])>,
    transform: Transform,
    motions: Option<u8>,
    max_motions: Option<u8>,
    method: u8,
    max_iterations: Option<u8>,
    return_depths: bool,
    seed: u64,
}

impl MultiFrameCase {
    fn request(&self) -> MultiFrameRequest {
        let count = usize::from(self.frames % 7) + 2;
        let mut frames: Vec<Vec<[f64; 2]>> = match &self.base {
            Base::Raw(points) => {
                let first: Vec<[f64; 2]> = points.iter().map(|p| p.map(Coord::value)).collect();
                (0..count)
                    .map(|f| {
                        first
                            .iter()
                            .map(|p| [p[0] + f as f64, p[1] - 0.5 * f as f64])
                            .collect()
                    })
                    .collect()
            }
            Base::Scene {
                motions,
                per_motion,
                noise,
                seed,
            } => {
                let s = MultiFrameScene::generate(&MultiFrameSpec {
                    motions: usize::from(motions % 3) + 1,
                    points_per_motion: usize::from(per_motion % 40) + 1,
                    frames: count,
                    noise_px: f64::from(*noise) / 100.0,
                    seed: *seed,
                    ..MultiFrameSpec::default()
                });
                s.frames
                    .iter()
                    .map(|f| f.iter().map(|p| [p.x, p.y]).collect())
                    .collect()
            }
        };
        for &(f, i, p) in &self.edits {
            if let Some(slot) = frames
                .get_mut(usize::from(f))
                .and_then(|frame| frame.get_mut(usize::from(i)))
            {
                *slot = p.map(Coord::value);
            }
        }
        frames.iter_mut().for_each(|f| self.transform.apply(f));
        MultiFrameRequest {
            frames: frames
                .into_iter()
                .map(|f| f.into_iter().map(Some).collect())
                .collect(),
            motions: self.motions.map(usize::from),
            method: Some(METHODS[usize::from(self.method) % METHODS.len()]),
            options: MultiFrameRequestOptions {
                max_iterations: self.max_iterations.map(usize::from),
                return_depths: Some(self.return_depths),
                max_motions: self.max_motions.map(usize::from),
                seed: Some(self.seed),
                // Odd seeds also reject outliers (no new field: stored cases decode as before).
                reject_outliers: Some(self.seed % 2 == 1),
            },
            image_size: None,
        }
    }
}

/// Every multi-frame method of the contract, each drawn by the fuzzer (`method % 9`; it was
/// `Method::ALL[method % 6]`, which never drew `siminit-lsa`, `pairwise` or `fused-lsa`). The
/// match in [`method_index`] fails to compile when a method is added and not listed here.
const METHODS: [MethodDto; 9] = [
    MethodDto::Gpca,
    MethodDto::Lsa,
    MethodDto::DepthinitGpca,
    MethodDto::DepthinitLsa,
    MethodDto::SeginitGpca,
    MethodDto::SeginitLsa,
    MethodDto::Pairwise,
    MethodDto::SiminitLsa,
    MethodDto::FusedLsa,
];

/// A method's place in [`METHODS`] (exhaustive: a new method must be added there).
fn method_index(method: MethodDto) -> usize {
    match method {
        MethodDto::Gpca => 0,
        MethodDto::Lsa => 1,
        MethodDto::DepthinitGpca => 2,
        MethodDto::DepthinitLsa => 3,
        MethodDto::SeginitGpca => 4,
        MethodDto::SeginitLsa => 5,
        MethodDto::Pairwise => 6,
        MethodDto::SiminitLsa => 7,
        MethodDto::FusedLsa => 8,
    }
}

/// Whether `data` decodes to a structured case: [`solve`] skips data that does not, so a saved input
/// that no longer decoded would replay as a silent no-op (the derived decoding of today's `Case`
/// cannot fail, a field with a fallible `Arbitrary` could). Also checks that [`METHODS`] and
/// [`method_index`] agree.
pub fn decodes(data: &[u8]) -> bool {
    assert!(METHODS
        .iter()
        .enumerate()
        .all(|(i, &m)| method_index(m) == i));
    Case::arbitrary(&mut Unstructured::new(data)).is_ok()
}

/// The structured case `data` decodes to, for reading a failing input.
pub fn describe(data: &[u8]) -> String {
    format!("{:#?}", Case::arbitrary(&mut Unstructured::new(data)))
}
