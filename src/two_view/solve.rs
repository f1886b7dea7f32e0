//! The two-view pipeline from end to end (DESIGN.md §3): the stages in order, from the checked input to
//! the solution.

use crate::parallel;
use crate::solve_error::SolveError;
use crate::two_view::closed_form::multibody::Multibody;
use crate::two_view::fit::{Fit, Start};
use crate::two_view::hypotheses::search::Search;
use crate::two_view::input::{points_needed, Init, MotionModel, TwoViewInput, TwoViewOptions};
use crate::two_view::labelling::smooth::Neighbourhood;
use crate::two_view::problem::Problem;
use crate::two_view::selection::starts::Choices;
use crate::two_view::solution::{Criterion, ModelSelection, TwoViewSolution};
use crate::two_view::{
    calibrated, choice, motions, sampled, solution, translating, translation_choice,
};

/// The fits on which the candidate numbers of motions are compared when n is estimated: from every
/// start, as the chosen n is returned. Measured against the single-choice fits with the a-contrario
/// test of [`motions::alone`] (the rule of that time, the largest candidate that passes it): n right on 120 against 116 of the 155 Hopkins155 pairs, 11
/// against 10 of 22 KT3DMoSeg pairs, 12 against 10 of 14 adelaide_static pairs, 60 against 59 of 60
/// synthetic scenes with 40 % wrong matches (with the unique-support fraction, the criterion before,
/// the single-choice fits were the better ones).
const COMPARE: Choices = Choices::Diverse;

/// Solve the two-view problem: estimate (or take) n, fit and refine the motions, label the points
/// (above [`sampled::SAMPLED_ABOVE`] matches, on a sample of them first, [`sampled`]).
pub fn solve(
    input: &TwoViewInput,
    options: &TwoViewOptions,
) -> Result<TwoViewSolution, SolveError> {
    let problem = Problem::new(input)?;
    if options.motion_model == MotionModel::Translation {
        let fit = translating::fit(&problem, options)?;
        return Ok(solution::finish(
            &problem,
            None,
            fit,
            None,
            ModelSelection::given(),
        ));
    }
    if let Some(sample) = sampled::sample_of(&problem, options) {
        match solve(&problem.pixels_of(&sample), &sampled::on_sample(options)) {
            Ok(found) => return sampled::label_all(&problem, found, options),
            Err(SolveError::DeadlineExceeded(d)) => return Err(d.into()),
            // A sample the solver cannot take (its points coincide where others do not, say): the
            // whole problem is solved.
            Err(_) => {}
        }
    }
    let candidates = motions::candidates(&problem, options)?;
    let most = candidates.iter().copied().max().unwrap_or(1);
    // The closed forms come first (they do not depend on the search): a start unless `init` is
    // `sampling`, and (n estimated) the rank evidence, each candidate's in turn up to the first that
    // fits cleanly.
    let has_closed_form = |n: usize| {
        problem.len() >= points_needed(n)
            && (options.init != Init::Sampling || options.motions.is_none())
    };
    let is_clean = |n: usize, algebraic: &Option<(motions::Algebraic, Multibody)>| {
        algebraic
            .as_ref()
            .is_some_and(|(gap, _)| motions::is_clean(n, gap, problem.len()))
    };
    let mut closed_forms = Vec::with_capacity(candidates.len());
    for &n in &candidates {
        options.deadline.check()?;
        let algebraic = if has_closed_form(n) {
            Some(motions::algebraic(&problem, n, &options.deadline)?)
        } else {
            None
        };
        let clean = is_clean(n, &algebraic);
        closed_forms.push((n, algebraic));
        if clean && options.motions.is_none() {
            break;
        }
    }
    // Where the last fits cleanly (the correspondences are exact up to rounding), no sample can add
    // to it: no robust search is run, as for `init: "algebraic"` with n given.
    let exact = options.init == Init::Auto
        && closed_forms
            .last()
            .is_some_and(|(n, algebraic)| is_clean(*n, algebraic));
    let search = if exact || (options.motions.is_some() && options.init == Init::Algebraic) {
        Search::none(&problem, options)
    } else {
        Search::run(&problem, most, options)?
    };
    let mut evidence: Vec<motions::Evidence> = closed_forms
        .into_iter()
        .map(|(n, algebraic)| motions::Evidence::new(n, algebraic, &search))
        .collect();
    let graph = Neighbourhood::of_solve(&problem, options);
    let fit_n = |mb: Option<&Multibody>, n: usize, choices: Choices| {
        choice::fit_motions(&problem, &graph, mb, &search, n, choices, options)
    };
    // A candidate's closed form, a start unless `init` is `sampling`.
    let closed_form = |e: &mut motions::Evidence| {
        e.multibody
            .take()
            .filter(|_| options.init != Init::Sampling)
    };
    let fit_candidate = |e: &mut motions::Evidence, choices: Choices| {
        let mb = closed_form(e);
        let fit = fit_n(mb.as_ref(), e.score.motions, choices);
        (mb, fit)
    };
    // The returned general fit's noisiest motion regrouped (`two_view::regroup`), where it was
    // searched for: not for exact data, a closed-form-only request, a translational answer or the
    // multi-frame solvers' frame pairs; never into an answer with a weak motion.
    let regroup = |fit: Fit| -> Result<Fit, SolveError> {
        if options.regroup
            && !exact
            && options.init != Init::Algebraic
            && fit.start != Start::Translation
        {
            let strong = |f: &Fit| {
                solution::weak_motions_among(&f.labels, &f.outliers, f.fundamentals.len())
                    .is_empty()
            };
            choice::regrouped(&problem, &graph, &search, fit, strong, options)
        } else {
            Ok(fit)
        }
    };
    let last = evidence.len() - 1;
    let (criterion, margin, mb, mut fitted) = if options.motions.is_some() {
        let (mb, fit) = fit_candidate(&mut evidence[0], Choices::Diverse);
        let fit = if options.motion_model == MotionModel::Auto {
            translation_choice::favoured(&problem, &search, fit?, options)?
        } else {
            fit?
        };
        (Criterion::Given, None, mb, regroup(fit)?)
    } else if evidence[last].is_clean(problem.len()) {
        let (mb, fit) = fit_candidate(&mut evidence[last], Choices::Diverse);
        (Criterion::Rank, None, mb, fit?)
    } else {
        // Candidates are compared on their fits from every start (COMPARE), and the chosen one is
        // returned as fitted. Each candidate is fitted on its own (on the thread pool) and read in
        // candidate order.
        let closed_forms: Vec<(usize, Option<Multibody>)> = evidence
            .iter_mut()
            .map(|e| (e.score.motions, closed_form(e)))
            .collect();
        let fitted = parallel::map(&closed_forms, |(n, mb)| {
            let fit = fit_n(mb.as_ref(), *n, COMPARE)?;
            let support = motions::unique_support(&problem, &fit);
            let alone = motions::alone(&problem, &fit, &search.background);
            let score = motions::score(&problem, &graph, &fit, &search, options.smoothing);
            Ok::<_, SolveError>((fit, support, alone, score))
        });
        let mut fits = Vec::with_capacity(evidence.len());
        let mut judged = Vec::with_capacity(evidence.len());
        for ((e, (_, mb)), outcome) in evidence.iter_mut().zip(closed_forms).zip(fitted) {
            let (fit, support, alone, score) = outcome?;
            e.score.support = Some(support);
            e.score.log10_nfa_alone = Some(alone.log10_nfa);
            e.score.consensus_alone = Some(alone.consensus);
            e.score.score = Some(score);
            judged.push((e.score.motions, alone, score));
            fits.push((mb, fit));
        }
        let (best, margin) = motions::choose(&judged);
        let (mb, compared) = fits.swap_remove(best);
        let n = evidence[best].score.motions;
        // One motion has one choice: its single-choice fit is already the full one.
        let fit = if n > 1 && COMPARE != Choices::Diverse {
            fit_n(mb.as_ref(), n, Choices::Diverse)?
        } else {
            compared
        };
        (Criterion::Score, margin, mb, regroup(fit)?)
    };
    let essentials = calibrated::essentials(&problem, &mut fitted, options)?;
    let model_selection = ModelSelection {
        estimated: options.motions.is_none(),
        criterion,
        scores: evidence.into_iter().map(|e| e.score).collect(),
        margin,
    };
    Ok(solution::finish(
        &problem,
        mb,
        fitted,
        essentials,
        model_selection,
    ))
}
