//! `envmap bench`: steady-state frame times, reported as median and p95.

use crate::args::{Backend, SceneArgs};
use anyhow::Result;
use envmap_core::cpu;
use std::time::{Duration, Instant};

/// Summary statistics of a set of frame times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// The median.
    pub median: Duration,
    /// The 95th percentile (nearest rank).
    pub p95: Duration,
    /// The fastest frame.
    pub min: Duration,
    /// The mean.
    pub mean: Duration,
}

impl Stats {
    /// Summarise `times`, which must not be empty.
    pub fn of(times: &[Duration]) -> Stats {
        let mut t = times.to_vec();
        t.sort();
        let n = t.len();
        let median = if n % 2 == 1 { t[n / 2] } else { (t[n / 2 - 1] + t[n / 2]) / 2 };
        // Nearest-rank percentile: the smallest value with at least 95 % at or below it.
        let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
        let mean = t.iter().sum::<Duration>() / n as u32;
        Stats { median, p95: t[rank - 1], min: t[0], mean }
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Run the benchmark and print the result.
pub fn run(args: &SceneArgs, frames: u32, warmup: u32) -> Result<()> {
    let env = crate::load_env(args)?;
    let (scene, camera, settings) = (args.scene(), args.camera(), args.settings());
    let frame = || -> Result<()> {
        match args.backend {
            Backend::Cpu => {
                cpu::render_linear(&scene, &camera, &env, &settings, None)?;
            }
        }
        Ok(())
    };
    for _ in 0..warmup {
        frame()?;
    }
    let mut times = Vec::with_capacity(frames as usize);
    for _ in 0..frames {
        let start = Instant::now();
        frame()?;
        times.push(start.elapsed());
    }
    let s = Stats::of(&times);
    println!(
        "backend: cpu reference renderer, {} threads; {}x{}, {} sample(s) a pixel; {} frames after {} warm-up",
        rayon::current_num_threads(),
        settings.width,
        settings.height,
        settings.samples,
        frames,
        warmup
    );
    println!(
        "frame time: median {:.2} ms, p95 {:.2} ms, min {:.2} ms, mean {:.2} ms; {:.1} fps at the median",
        ms(s.median),
        ms(s.p95),
        ms(s.min),
        ms(s.mean),
        1.0 / s.median.as_secs_f64()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats() {
        let t: Vec<Duration> = (1..=20).map(Duration::from_millis).collect();
        let s = Stats::of(&t);
        assert_eq!(s.median, Duration::from_micros(10_500));
        assert_eq!(s.p95, Duration::from_millis(19));
        assert_eq!(s.min, Duration::from_millis(1));
        let s = Stats::of(&[Duration::from_millis(7)]);
        assert_eq!((s.median, s.p95), (Duration::from_millis(7), Duration::from_millis(7)));
    }
}
