//! Progress for work that takes more than a moment.
//!
//! The bar appears only after [`DELAY`], so quick loads and renders print nothing, and
//! only on a terminal (indicatif hides itself when stderr is redirected).

use indicatif::{ProgressBar, ProgressStyle};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How long work runs before a bar is shown.
pub const DELAY: Duration = Duration::from_millis(300);

/// Run `work` while a watcher thread shows `message` and, when `total` is given, the
/// value of `counter` against it.
pub fn with_progress<T: Send>(
    message: &str,
    total: Option<u64>,
    counter: &AtomicUsize,
    work: impl FnOnce() -> T + Send,
) -> T {
    let done = AtomicBool::new(false);
    std::thread::scope(|s| {
        s.spawn(|| {
            let start = Instant::now();
            while start.elapsed() < DELAY {
                if done.load(Ordering::Acquire) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            let bar = match total {
                Some(n) => ProgressBar::new(n).with_style(
                    ProgressStyle::with_template("{msg} [{bar:30}] {percent}% {elapsed}")
                        .unwrap_or_else(|_| ProgressStyle::default_bar())
                        .progress_chars("=> "),
                ),
                None => ProgressBar::new_spinner(),
            };
            bar.set_message(message.to_string());
            while !done.load(Ordering::Acquire) {
                bar.set_position(counter.load(Ordering::Relaxed) as u64);
                bar.tick();
                std::thread::sleep(Duration::from_millis(50));
            }
            bar.finish_and_clear();
        });
        let out = work();
        done.store(true, Ordering::Release);
        out
    })
}
