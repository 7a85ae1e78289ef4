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
    // Set on the way out, panics included: otherwise a panicking `work` would leave the
    // watcher waiting, and the scope waiting for the watcher, forever.
    struct Done<'a>(&'a AtomicBool);
    impl Drop for Done<'_> {
        fn drop(&mut self) {
            self.0.store(true, Ordering::Release);
        }
    }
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
        let _done = Done(&done);
        work()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panicking_job_ends_the_watcher_instead_of_hanging_it() {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let counter = AtomicUsize::new(0);
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                with_progress("loading", None, &counter, || -> u32 { panic!("a decoder bug") })
            }));
            let _ = tx.send(r.is_err());
        });
        // Before the fix this never returned: the watcher waited for a `done` never set.
        assert_eq!(rx.recv_timeout(Duration::from_secs(20)), Ok(true));
    }
}
