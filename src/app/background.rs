//! The global methods' threads.

use std::sync::OnceLock;

/// Runs `work` (and the parallel loops in it) on the global methods'
/// threads: one fewer than the machine's cores, so that the window keeps
/// one to draw with while a solve runs.
pub fn in_background<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    static POOL: OnceLock<Option<rayon::ThreadPool>> = OnceLock::new();
    let pool = POOL.get_or_init(|| {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        rayon::ThreadPoolBuilder::new()
            .num_threads(cores.saturating_sub(1).max(1))
            .thread_name(|i| format!("global method {i}"))
            .build()
            .map_err(|e| log::error!("no threads for the global methods: {e}"))
            .ok()
    });
    match pool {
        Some(pool) => pool.install(work),
        None => work(),
    }
}
