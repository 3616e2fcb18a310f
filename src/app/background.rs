//! The global methods' threads.
//!
//! Solves and single images run on one fewer thread than the machine's
//! cores, so that the window keeps one to draw with. Progressive tracing
//! (the path tracer's passes) takes every core while the window is quiet,
//! and one fewer while it is being used: each pass is short, so the next
//! one follows the user within a pass.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// How long after the last input the window counts as in use.
pub const IN_USE_FOR: Duration = Duration::from_millis(500);

/// When the window last had input, in milliseconds after [`epoch`]
/// (`u64::MAX`: never).
static LAST_INPUT_MS: AtomicU64 = AtomicU64::new(u64::MAX);

fn epoch() -> Instant {
    static EPOCH: OnceLock<Instant> = OnceLock::new();
    *EPOCH.get_or_init(Instant::now)
}

/// Says that the user is using the window now (pointer, keys, scrolling).
pub fn note_input() {
    LAST_INPUT_MS.store(epoch().elapsed().as_millis() as u64, Ordering::Relaxed);
}

/// Whether the window had input within [`IN_USE_FOR`].
pub fn window_in_use() -> bool {
    let last = LAST_INPUT_MS.load(Ordering::Relaxed);
    last != u64::MAX && epoch().elapsed().as_millis() as u64 <= last + IN_USE_FOR.as_millis() as u64
}

/// The threads background work takes on a machine of `cores`: all of them
/// for progressive tracing while the window is quiet, else one fewer (at
/// least one).
pub fn threads(cores: usize, progressive: bool, in_use: bool) -> usize {
    if progressive && !in_use {
        cores.max(1)
    } else {
        cores.saturating_sub(1).max(1)
    }
}

/// The pool of `threads` threads on a machine of `cores`: one of two, all
/// of them or one fewer, each built once.
fn pool(threads: usize, cores: usize) -> Option<&'static rayon::ThreadPool> {
    static ALL: OnceLock<Option<rayon::ThreadPool>> = OnceLock::new();
    static ALL_BUT_ONE: OnceLock<Option<rayon::ThreadPool>> = OnceLock::new();
    let slot = if threads >= cores { &ALL } else { &ALL_BUT_ONE };
    slot.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("global method {i}"))
            .build()
            .map_err(|e| log::error!("no threads for the global methods: {e}"))
            .ok()
    })
    .as_ref()
}

fn run_on<R: Send>(progressive: bool, work: impl FnOnce() -> R + Send) -> R {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    match pool(threads(cores, progressive, window_in_use()), cores) {
        Some(pool) => pool.install(work),
        None => work(),
    }
}

/// Runs `work` (and the parallel loops in it) on one fewer thread than the
/// machine's cores.
pub fn in_background<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    run_on(false, work)
}

/// Runs one pass of progressive tracing: on every core while the window is
/// quiet, else on one fewer.
pub fn tracing_in_background<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    run_on(true, work)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quiet_window_lends_every_core_to_the_passes_and_a_busy_one_keeps_one() {
        assert_eq!(threads(2, true, false), 2);
        assert_eq!(threads(2, true, true), 1);
        assert_eq!(threads(8, false, false), 7);
        assert_eq!(threads(1, true, true), 1);
        assert_eq!(threads(1, false, false), 1);
    }

    #[test]
    fn input_marks_the_window_in_use_for_half_a_second() {
        note_input();
        assert!(window_in_use());
        LAST_INPUT_MS.store(0, Ordering::Relaxed);
        std::thread::sleep(IN_USE_FOR + Duration::from_millis(50));
        assert!(!window_in_use());
    }
}
