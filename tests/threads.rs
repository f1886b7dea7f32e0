//! Thread-count independence: the same requests solved on thread pools of 1 and 4 threads give the
//! same responses, compared whole as JSON (labels, every F, camera and score to the last bit; only
//! `timings_ms` is left out).

use multibody::api::{self, ApiError, Limits};
use multibody::deadline::Deadline;
use multibody::synth::{Contaminated, Layout, OutlierKind, SceneSpec};
use serde::Serialize;
use serde_json::Value;
use std::path::Path;

/// A request body from `examples/`, with `motions` removed when `estimate` (so n is estimated and
/// every candidate is solved).
fn example(name: &str, estimate: bool) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    let mut request: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    if estimate {
        request.as_object_mut().unwrap().remove("motions");
    }
    serde_json::to_vec(&request).unwrap()
}

/// `matches` matches of 2 motions at 0.5 px, 40 % of them re-paired (as `multibody synth two-view
/// --motions 2 --points 0.6N --noise 0.5 --outliers 0.4 --give-motions` makes them): 3000 is more than
/// the 1000 the hypotheses are scored on, 6000 more than the 4000 above which the motions are found on
/// a sample.
fn contaminated_pair(matches: usize) -> Vec<u8> {
    let spec = SceneSpec {
        motions: 2,
        points_per_motion: matches * 3 / 10,
        noise_px: 0.5,
        seed: 0,
        ..SceneSpec::default()
    };
    let data = Contaminated::generate(&spec, 0.4, OutlierKind::Repaired);
    let xy = |v: &[nalgebra::Vector2<f64>]| v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    let request = serde_json::json!({"x1": xy(&data.x1), "x2": xy(&data.x2), "motions": 2});
    assert_eq!(data.x1.len(), matches);
    serde_json::to_vec(&request).unwrap()
}

/// `motions` bodies of 100 matches that only translate, interleaved, among 40 % wrong matches at
/// 0.5 px, with `options.motion_model` set to `model` (`translation`: the robust closed form's
/// samples on the pool; `auto` with two bodies at seed 0: a general answer with a weak motion, and
/// the translational trial that replaces it).
fn translating_pair(motions: usize, seed: u64, model: &str) -> Vec<u8> {
    let spec = SceneSpec {
        motions,
        points_per_motion: 100,
        layout: Layout::Interleaved,
        translating: true,
        noise_px: 0.5,
        seed,
        ..SceneSpec::default()
    };
    let data = Contaminated::generate(&spec, 0.4, OutlierKind::Repaired);
    let xy = |v: &[nalgebra::Vector2<f64>]| v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    let request = serde_json::json!({"x1": xy(&data.x1), "x2": xy(&data.x2), "motions": motions,
                                     "options": {"motion_model": model}});
    serde_json::to_vec(&request).unwrap()
}

/// 2 x 1 100 tracks over 8 frames at 0.5 px, about 30 % of the entries lost by the simulated tracker
/// (as `multibody synth multi-frame --motions 2 --points 1100 --noise 0.5 --missing 0.3
/// --give-motions` makes them): more than the 2 000 above which `fused-lsa` finds the motions on a
/// sample and labels the other tracks after.
fn many_tracks() -> Vec<u8> {
    use multibody::synth::{MultiFrameScene, MultiFrameSpec};
    let s = MultiFrameScene::generate(&MultiFrameSpec {
        motions: 2,
        points_per_motion: 1100,
        noise_px: 0.5,
        ..MultiFrameSpec::default()
    });
    let seq = multibody::eval::Sequence {
        name: "many".into(),
        category: "synthetic".into(),
        motions: 2,
        frames: s.frames,
        visible: None,
        labels: s.labels,
    };
    let tracks = multibody::eval::tracked(&seq, 0.3, 0).tracks();
    let frames: Vec<Vec<Option<[f64; 2]>>> = tracks
        .frames
        .iter()
        .map(|f| f.iter().map(|x| x.map(|x| [x.x, x.y])).collect())
        .collect();
    assert!(frames[0].len() > multibody::multi_frame::SAMPLED_ABOVE);
    serde_json::to_vec(&serde_json::json!({"frames": frames, "motions": 2})).unwrap()
}

/// `run` of `body` on a pool of `threads` threads, serialised without `timings_ms`.
fn solved<R: Serialize + Send>(
    body: &[u8],
    threads: usize,
    run: fn(&[u8], &Limits, Deadline) -> Result<R, ApiError>,
) -> String {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    assert_eq!(pool.current_num_threads(), threads);
    let response = pool
        .install(|| run(body, &Limits::default(), Deadline::none()))
        .unwrap();
    let mut value = serde_json::to_value(&response).unwrap();
    value.as_object_mut().unwrap().remove("timings_ms");
    serde_json::to_string(&value).unwrap()
}

/// Both answers equal, whole; on a difference, the first differing place is shown.
fn assert_same(name: &str, one: &str, four: &str) {
    let at = one
        .bytes()
        .zip(four.bytes())
        .position(|(a, b)| a != b)
        .unwrap_or(one.len().min(four.len()));
    let around = |s: &str| {
        s.get(at.saturating_sub(80)..(at + 80).min(s.len()))
            .map(str::to_owned)
    };
    assert!(
        one == four,
        "{name}: 1 and 4 threads differ at byte {at}: {:?} vs {:?}",
        around(one),
        around(four)
    );
}

#[test]
fn a_multi_frame_request_has_the_same_answer_on_1_and_4_threads() {
    // fused-lsa with missing entries, n estimated (every candidate, the frame pairs, the preference
    // and LSA affinities, the factorisations), and a complete sequence with n given.
    for (name, estimate) in [
        ("kt3dmoseg_seq028_clip01_multi_frame.json", true),
        ("hopkins155_cars1_multi_frame.json", false),
    ] {
        let body = example(name, estimate);
        let one = solved(&body, 1, api::multi_frame::run);
        let four = solved(&body, 4, api::multi_frame::run);
        assert!(one.contains("\"labels\"") && one.contains("\"fundamental_matrices\""));
        assert_same(name, &one, &four);
    }
}

#[test]
fn a_multi_frame_request_solved_on_a_sample_of_its_tracks_has_the_same_answer_on_1_and_4_threads() {
    let body = many_tracks();
    let one = solved(&body, 1, api::multi_frame::run);
    let four = solved(&body, 4, api::multi_frame::run);
    assert!(one.contains("\"labels\"") && one.contains("\"fundamental_matrices\""));
    assert_same("2 200 tracks", &one, &four);
}

#[test]
fn a_two_view_request_has_the_same_answer_on_1_and_4_threads() {
    for (name, body) in [
        (
            "cars1, n estimated",
            example("hopkins155_cars1_two_view.json", true),
        ),
        ("two_view.json", example("two_view.json", false)),
        ("3000 matches", contaminated_pair(3000)),
        ("6000 matches, solved on a sample", contaminated_pair(6000)),
        (
            "3 translating bodies",
            translating_pair(3, 0, "translation"),
        ),
        (
            "2 translating bodies, a weak general answer",
            translating_pair(2, 0, "auto"),
        ),
    ] {
        let one = solved(&body, 1, api::two_view::run);
        let four = solved(&body, 4, api::two_view::run);
        assert!(one.contains("\"labels\"") && one.contains("\"fundamental_matrices\""));
        assert_same(name, &one, &four);
    }
}
