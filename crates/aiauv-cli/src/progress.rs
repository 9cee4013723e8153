//! Progress on stderr while long work runs (the ξ(0) search, long simulations), when stderr is a
//! terminal and `--quiet` is not given; and Ctrl-C, which stops the work and keeps what it
//! computed (a second Ctrl-C ends the program at once).

use aiauv_sim::progress::{Progress, observe};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal as _;
use std::sync::Arc;
use std::time::Duration;

/// The exit code of a run stopped by Ctrl-C (128 + SIGINT, as shells report it).
pub const INTERRUPTED: u8 = 130;

/// Shows progress until dropped.
pub struct Shown(Option<ProgressBar>);

impl Drop for Shown {
    fn drop(&mut self) {
        observe(None);
        if let Some(b) = self.0.take() {
            b.finish_and_clear();
        }
    }
}

/// One line for a progress report.
pub fn describe(p: &Progress) -> String {
    match p {
        Progress::Search {
            evaluations,
            max_evaluations,
            best_violation,
            worst_constraint,
            elapsed_s,
        } => {
            let best = if *best_violation <= 0.0 {
                "an admissible point found".to_string()
            } else {
                format!("closest misses {worst_constraint} by {best_violation:.3e}")
            };
            format!(
                "xi(0) search: {evaluations}/{max_evaluations} evaluations, {best}, {elapsed_s:.0} s"
            )
        }
        Progress::Simulation { t, t_end } => format!("simulating: t = {t:.2} of {t_end} s"),
    }
}

/// Starts showing progress (nothing when `quiet` or stderr is not a terminal), and installs the
/// Ctrl-C handler.
pub fn start(quiet: bool) -> Shown {
    let _ = ctrlc::set_handler(|| {
        if aiauv_sim::interrupt::requested() {
            std::process::exit(i32::from(INTERRUPTED));
        }
        aiauv_sim::interrupt::request();
    });
    if quiet || !std::io::stderr().is_terminal() {
        return Shown(None);
    }
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.enable_steady_tick(Duration::from_millis(200));
    let shown = bar.clone();
    observe(Some(Arc::new(move |p: &Progress| {
        shown.set_message(describe(p));
    })));
    Shown(Some(bar))
}
