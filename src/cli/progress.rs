//! Progress on stderr for the long-running commands, drawn only when stderr is a terminal (so
//! redirected output and CI logs stay clean): a bar for sweeps, a spinner for single solves.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Duration;

/// A bar of `steps` steps, with a message for what runs now.
pub fn bar(steps: u64) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(steps), target);
    if let Ok(style) =
        ProgressStyle::with_template("[{bar:30}] {pos}/{len} {elapsed_precise} {msg}")
    {
        bar.set_style(style.progress_chars("#>-"));
    }
    bar
}

/// A spinner saying `message` that appears only once the work has run for a second (quick solves
/// print nothing); finish it with `finish_and_clear`.
pub fn spinner(message: &str) -> ProgressBar {
    let spinner = ProgressBar::hidden();
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} {elapsed}") {
        spinner.set_style(style);
    }
    spinner.set_message(message.to_string());
    if std::io::stderr().is_terminal() {
        let shown = spinner.clone();
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_secs(1));
            if !shown.is_finished() {
                shown.set_draw_target(ProgressDrawTarget::stderr());
                shown.enable_steady_tick(Duration::from_millis(100));
            }
        });
    }
    spinner
}
