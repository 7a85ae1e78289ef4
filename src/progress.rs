//! Progress for work that takes more than a moment.
//!
//! Nothing shows for work done within [`DELAY`]. After it, on a terminal, a bar (or a
//! spinner where the amount of work is not known) with the time taken and an estimate of
//! the time left; where stderr is a pipe or a file, one line when the stage starts to
//! take time, and where its amount is known, a line with the share done and the time
//! left every [`PIPED_EVERY`].

use indicatif::{ProgressBar, ProgressStyle};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How long work runs before a bar is shown.
pub const DELAY: Duration = Duration::from_millis(300);

/// How often a stage whose amount is known says how far it is, when stderr is not a
/// terminal.
pub const PIPED_EVERY: Duration = Duration::from_secs(15);

/// The time left at the rate so far, in words (`None` before there is a rate).
fn time_left(done: u64, total: u64, elapsed: Duration) -> Option<String> {
    (done > 0 && done <= total).then(|| {
        let left = elapsed.as_secs_f64() * (total - done) as f64 / done as f64;
        if left < 90.0 { format!("{left:.0} s") } else { format!("{:.0} min", left / 60.0) }
    })
}

/// [`with_progress`] for work whose amount is not known: a spinner (on a terminal) or one
/// line (piped) once it takes longer than [`DELAY`].
pub fn with_spinner<T: Send>(message: &str, work: impl FnOnce() -> T + Send) -> T {
    with_progress(message, None, &AtomicUsize::new(0), work)
}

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
            if !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
                eprintln!("{message}...");
                let mut said = Instant::now();
                while !done.load(Ordering::Acquire) {
                    std::thread::sleep(Duration::from_millis(50));
                    if let Some(n) = total.filter(|_| said.elapsed() >= PIPED_EVERY) {
                        let k = counter.load(Ordering::Relaxed) as u64;
                        let left = time_left(k, n, start.elapsed())
                            .map_or(String::new(), |t| format!(", about {t} left"));
                        eprintln!(
                            "{message}: {:.0} % after {:.0} s{left}",
                            100.0 * k as f64 / n.max(1) as f64,
                            start.elapsed().as_secs_f64()
                        );
                        said = Instant::now();
                    }
                }
                return;
            }
            let bar = match total {
                Some(n) => ProgressBar::new(n).with_style(
                    ProgressStyle::with_template("{msg} [{bar:30}] {percent}% {elapsed}, about {eta} left")
                        .unwrap_or_else(|_| ProgressStyle::default_bar())
                        .progress_chars("=> "),
                ),
                None => ProgressBar::new_spinner().with_style(
                    ProgressStyle::with_template("{spinner} {msg} {elapsed}")
                        .unwrap_or_else(|_| ProgressStyle::default_spinner()),
                ),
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
    fn the_time_left_is_the_rate_so_far() {
        assert_eq!(time_left(0, 10, Duration::from_secs(5)), None);
        assert_eq!(time_left(5, 10, Duration::from_secs(4)).as_deref(), Some("4 s"));
        assert_eq!(time_left(1, 10, Duration::from_secs(60)).as_deref(), Some("9 min"));
        assert_eq!(time_left(10, 10, Duration::from_secs(60)).as_deref(), Some("0 s"));
    }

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
