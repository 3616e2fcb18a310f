//! Background work that serves the latest request: the editor's overlays
//! today, the global renderers next. A [`LatestJob`] owns one worker thread.
//! A new request replaces any request still waiting, so at most one stale
//! computation runs and a frame never waits; the work in flight finishes
//! and is shown, marked stale, until a newer result arrives (work that is
//! worth nothing once stale is stopped with [`LatestJob::cancel`], which
//! the work notices through [`Progress::is_cancelled`]).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

/// How far a job is, and whether it should stop.
#[derive(Debug, Default)]
pub struct Progress {
    done: AtomicU64,
    total: AtomicU64,
    cancelled: AtomicBool,
}

impl Progress {
    /// The number of steps the work will take.
    pub fn set_total(&self, steps: u64) {
        self.total.store(steps, Ordering::Relaxed);
    }

    /// `steps` more are done.
    pub fn advance(&self, steps: u64) {
        self.done.fetch_add(steps, Ordering::Relaxed);
    }

    /// Done over total, in `[0, 1]`; `None` before a total is known.
    pub fn fraction(&self) -> Option<f32> {
        let total = self.total.load(Ordering::Relaxed);
        (total > 0)
            .then(|| (self.done.load(Ordering::Relaxed) as f64 / total as f64).min(1.0) as f32)
    }

    /// The work's result is no longer wanted: it should return soon.
    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }
}

/// A result the worker finished, with the key it was computed for.
#[derive(Debug)]
pub struct Finished<K, R> {
    pub key: K,
    pub value: R,
    /// Wall time the work took.
    pub elapsed: Duration,
}

/// What the worker is doing, for a progress bar.
#[derive(Clone, Debug)]
pub enum JobStatus {
    /// Nothing asked for is unfinished.
    Idle,
    /// Working (or about to) on the latest request.
    Running {
        fraction: Option<f32>,
        elapsed: Duration,
    },
}

/// How long work runs before its progress is drawn over the view: shorter
/// work (a light move's back-substitution, an overlay while the lights
/// orbit) would flash a box for a frame or two, solve after solve.
pub const PROGRESS_DELAY: Duration = Duration::from_millis(300);

impl JobStatus {
    /// Running for [`PROGRESS_DELAY`] or longer: its progress is worth
    /// drawing.
    pub fn is_lasting(&self) -> bool {
        matches!(self, Self::Running { elapsed, .. } if *elapsed >= PROGRESS_DELAY)
    }
}

type Work<R> = Box<dyn FnOnce(&Progress) -> Option<R> + Send>;

struct Request<K, R> {
    key: K,
    work: Work<R>,
    progress: Arc<Progress>,
}

struct State<K, R> {
    waiting: Option<Request<K, R>>,
    /// The progress of the work in flight and when it started.
    running: Option<(Arc<Progress>, Instant)>,
    finished: Option<Finished<K, R>>,
    shutdown: bool,
}

struct Shared<K, R> {
    state: Mutex<State<K, R>>,
    wake: Condvar,
}

impl<K, R> Shared<K, R> {
    // A panic in the work is caught outside the lock, so a poisoned lock
    // still holds consistent state.
    fn lock(&self) -> MutexGuard<'_, State<K, R>> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// One worker thread computing `R` for the latest key `K` asked for.
pub struct LatestJob<K: Send + 'static, R: Send + 'static> {
    name: String,
    shared: Arc<Shared<K, R>>,
    /// Whether the worker thread was started (it starts with the first request).
    started: bool,
    /// Called on the worker after each result (to wake the UI).
    on_finish: Arc<dyn Fn() + Send + Sync>,
    /// The key last asked for, and its progress.
    requested: Option<(K, Arc<Progress>)>,
    latest: Option<Finished<K, R>>,
}

impl<K: Clone + PartialEq + Send + 'static, R: Send + 'static> LatestJob<K, R> {
    /// A job whose worker calls `on_finish` after each result; the thread
    /// starts with the first request.
    pub fn new(name: &str, on_finish: impl Fn() + Send + Sync + 'static) -> Self {
        Self {
            name: name.to_owned(),
            shared: Arc::new(Shared {
                state: Mutex::new(State {
                    waiting: None,
                    running: None,
                    finished: None,
                    shutdown: false,
                }),
                wake: Condvar::new(),
            }),
            started: false,
            on_finish: Arc::new(on_finish),
            requested: None,
            latest: None,
        }
    }

    /// Whether `key` is not what was last asked for: callers test this
    /// before gathering the inputs of a request.
    pub fn wants(&self, key: &K) -> bool {
        self.requested.as_ref().is_none_or(|(k, _)| k != key)
    }

    /// Asks for the result for `key`, computed by `work` on the worker.
    /// `work` returns `None` when it stopped because it was cancelled. A
    /// request still waiting is dropped; the work in flight goes on. Asking
    /// again for the key last asked for does nothing.
    pub fn request(&mut self, key: K, work: impl FnOnce(&Progress) -> Option<R> + Send + 'static) {
        if !self.wants(&key) {
            return;
        }
        let progress = Arc::new(Progress::default());
        self.requested = Some((key.clone(), Arc::clone(&progress)));
        if !self.started {
            self.started = self.spawn();
        }
        self.shared.lock().waiting = Some(Request {
            key,
            work: Box::new(work),
            progress,
        });
        self.shared.wake.notify_one();
    }

    /// Starts the worker; `false` (logged) when the system refuses a thread,
    /// and the next request tries again. The thread is never joined: it
    /// ends after its work once the job is dropped.
    fn spawn(&self) -> bool {
        let (shared, on_finish) = (Arc::clone(&self.shared), Arc::clone(&self.on_finish));
        std::thread::Builder::new()
            .name(self.name.clone())
            .spawn(move || work_loop(&shared, on_finish.as_ref()))
            .map_err(|e| log::error!("cannot start the {} worker: {e}", self.name))
            .is_ok()
    }

    /// Stops the work in flight and drops the request waiting; the last
    /// finished result stays.
    pub fn cancel(&mut self) {
        self.requested = None;
        let mut state = self.shared.lock();
        state.waiting = None;
        if let Some((progress, _)) = &state.running {
            progress.cancel();
        }
    }

    /// Whether the worker has work in flight or waiting: a caller whose
    /// inputs cost something to gather asks again once it is not.
    pub fn is_busy(&self) -> bool {
        let state = self.shared.lock();
        state.running.is_some() || state.waiting.is_some()
    }

    /// The newest finished result, taking in what the worker finished.
    pub fn latest(&mut self) -> Option<&Finished<K, R>> {
        if let Some(finished) = self.shared.lock().finished.take() {
            self.latest = Some(finished);
        }
        self.latest.as_ref()
    }

    /// Whether the newest finished result is for the key last asked for.
    pub fn is_current(&mut self) -> bool {
        let requested = self.requested.as_ref().map(|(k, _)| k.clone());
        match (self.latest(), requested) {
            (Some(finished), Some(key)) => finished.key == key,
            _ => false,
        }
    }

    /// Whether work on the latest request is unfinished (see [`Self::status`]).
    pub fn is_running(&mut self) -> bool {
        matches!(self.status(), JobStatus::Running { .. })
    }

    /// Idle, or the progress of the work on the latest request.
    pub fn status(&mut self) -> JobStatus {
        if self.requested.is_none() || self.is_current() {
            return JobStatus::Idle;
        }
        let state = self.shared.lock();
        match &state.running {
            Some((progress, started)) => JobStatus::Running {
                fraction: progress.fraction(),
                elapsed: started.elapsed(),
            },
            None => JobStatus::Running {
                fraction: None,
                elapsed: Duration::ZERO,
            },
        }
    }
}

fn work_loop<K, R>(shared: &Shared<K, R>, on_finish: &(dyn Fn() + Send + Sync)) {
    loop {
        let request = {
            let mut state = shared.lock();
            loop {
                if state.shutdown {
                    return;
                }
                if let Some(request) = state.waiting.take() {
                    state.running = Some((Arc::clone(&request.progress), Instant::now()));
                    break request;
                }
                state = shared
                    .wake
                    .wait(state)
                    .unwrap_or_else(PoisonError::into_inner);
            }
        };
        let started = Instant::now();
        let progress = Arc::clone(&request.progress);
        let value = catch_unwind(AssertUnwindSafe(|| (request.work)(&progress)))
            .map_err(|_| log::error!("a background job panicked; its result is dropped"))
            .ok()
            .flatten();
        let mut state = shared.lock();
        state.running = None;
        if let Some(value) = value.filter(|_| !progress.is_cancelled()) {
            state.finished = Some(Finished {
                key: request.key,
                value,
                elapsed: started.elapsed(),
            });
            drop(state);
            on_finish();
        }
    }
}

impl<K: Send + 'static, R: Send + 'static> Drop for LatestJob<K, R> {
    /// Cancels the work and lets the worker end after it: dropping a job
    /// (an overlay turned off, the editor closing) never waits for it.
    fn drop(&mut self) {
        let mut state = self.shared.lock();
        state.shutdown = true;
        if let Some((progress, _)) = &state.running {
            progress.cancel();
        }
        drop(state);
        self.shared.wake.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc;

    /// Polls until the job has a result for the key last asked for.
    fn wait_current<K: Clone + PartialEq + Send, R: Send>(job: &mut LatestJob<K, R>) {
        let deadline = Instant::now() + Duration::from_secs(20);
        while !job.is_current() {
            assert!(Instant::now() < deadline, "the job never finished");
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    #[test]
    fn progress_is_drawn_only_for_work_that_lasts() {
        let running = |elapsed| JobStatus::Running {
            fraction: None,
            elapsed,
        };
        assert!(!JobStatus::Idle.is_lasting());
        assert!(!running(Duration::ZERO).is_lasting());
        assert!(!running(PROGRESS_DELAY - Duration::from_millis(1)).is_lasting());
        assert!(running(PROGRESS_DELAY).is_lasting());
        let (release, gate) = mpsc::channel::<()>();
        let mut job = LatestJob::new("test", || {});
        job.request(1, move |_| gate.recv().ok().map(|()| 10));
        std::thread::sleep(PROGRESS_DELAY + Duration::from_millis(50));
        assert!(job.status().is_lasting(), "{:?}", job.status());
        release.send(()).ok();
        wait_current(&mut job);
        assert!(!job.status().is_lasting());
    }

    #[test]
    fn the_latest_request_wins_and_a_request_replaced_while_waiting_never_runs() {
        let (release, gate) = mpsc::channel::<()>();
        let (ran, runs) = mpsc::channel::<u32>();
        let mut job = LatestJob::new("test", || {});
        let first_ran = ran.clone();
        job.request(1, move |_| {
            first_ran.send(1).ok();
            gate.recv().ok();
            Some(10)
        });
        assert_eq!(runs.recv().ok(), Some(1), "the first job started");
        for key in [2, 3] {
            let ran = ran.clone();
            job.request(key, move |_| {
                ran.send(key).ok();
                Some(key * 10)
            });
        }
        assert!(job.is_busy());
        assert!(matches!(job.status(), JobStatus::Running { .. }));
        release.send(()).ok();
        wait_current(&mut job);
        assert_eq!(job.latest().map(|f| (f.key, f.value)), Some((3, 30)));
        let later: Vec<u32> = runs.try_iter().collect();
        assert_eq!(later, [3], "the request replaced while waiting never ran");
        assert!(matches!(job.status(), JobStatus::Idle));
    }

    #[test]
    fn the_work_in_flight_is_shown_while_a_newer_request_waits() {
        // The overlays' case: the scene changes every frame while the
        // lights orbit, and each finished image must still reach the screen.
        let (release_first, first_gate) = mpsc::channel::<()>();
        let (release_second, second_gate) = mpsc::channel::<()>();
        let (started, first_started) = mpsc::channel::<()>();
        let mut job = LatestJob::new("test", || {});
        job.request(1, move |_| {
            started.send(()).ok();
            first_gate.recv().ok();
            Some(10)
        });
        first_started.recv().ok();
        job.request(2, move |_| {
            second_gate.recv().ok();
            Some(20)
        });
        release_first.send(()).ok();
        let deadline = Instant::now() + Duration::from_secs(20);
        while job.latest().is_none() {
            assert!(Instant::now() < deadline, "the first result never came");
            std::thread::sleep(Duration::from_millis(1));
        }
        assert_eq!(job.latest().map(|f| f.key), Some(1));
        assert!(!job.is_current(), "shown, marked stale");
        release_second.send(()).ok();
        wait_current(&mut job);
        assert_eq!(job.latest().map(|f| f.value), Some(20));
    }

    #[test]
    fn cancel_stops_the_work_in_flight_and_keeps_the_last_result() {
        let mut job = LatestJob::new("test", || {});
        job.request(1, |_| Some(1));
        wait_current(&mut job);
        let (started, running) = mpsc::channel::<()>();
        let (stopped, stop_seen) = mpsc::channel::<bool>();
        job.request(2, move |progress| {
            started.send(()).ok();
            let deadline = Instant::now() + Duration::from_secs(20);
            while !progress.is_cancelled() && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(1));
            }
            stopped.send(progress.is_cancelled()).ok();
            None
        });
        running.recv().ok();
        job.cancel();
        assert_eq!(stop_seen.recv().ok(), Some(true), "the work saw the cancel");
        assert_eq!(job.latest().map(|f| f.value), Some(1));
        assert!(matches!(job.status(), JobStatus::Idle));
    }

    #[test]
    fn the_same_key_is_computed_once_and_the_last_result_stays_while_computing() {
        let mut job = LatestJob::new("test", || {});
        let (counted, count) = mpsc::channel::<()>();
        for _ in 0..3 {
            let counted = counted.clone();
            job.request("a", move |_| {
                counted.send(()).ok();
                Some(1)
            });
        }
        wait_current(&mut job);
        assert_eq!(count.try_iter().count(), 1);
        assert!(!job.wants(&"a"));
        let (release, gate) = mpsc::channel::<()>();
        job.request("b", move |_| {
            gate.recv().ok();
            Some(2)
        });
        assert!(!job.is_current());
        assert_eq!(
            job.latest().map(|f| f.key),
            Some("a"),
            "the stale result is still there to be shown"
        );
        release.send(()).ok();
        wait_current(&mut job);
        assert_eq!(job.latest().map(|f| f.value), Some(2));
    }

    #[test]
    fn progress_reports_a_fraction_and_a_panicking_job_leaves_the_worker_alive() {
        let progress = Progress::default();
        assert_eq!(progress.fraction(), None);
        progress.set_total(4);
        progress.advance(1);
        assert_eq!(progress.fraction(), Some(0.25));
        progress.advance(10);
        assert_eq!(progress.fraction(), Some(1.0));

        let woken = Arc::new(AtomicU64::new(0));
        let counter = Arc::clone(&woken);
        let mut job = LatestJob::new("test", move || {
            counter.fetch_add(1, Ordering::Relaxed);
        });
        job.request(1, |_| -> Option<u32> { panic!("a bug in the work") });
        job.request(2, |_| Some(7));
        wait_current(&mut job);
        assert_eq!(job.latest().map(|f| f.value), Some(7));
        assert!(woken.load(Ordering::Relaxed) >= 1, "the UI was woken");
        job.cancel();
        assert!(matches!(job.status(), JobStatus::Idle));
    }
}
