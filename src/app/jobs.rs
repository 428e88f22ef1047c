//! Background work on named threads where only the newest job counts: starting a job cancels
//! the one before, and a result that arrives from a cancelled or superseded job is dropped, so
//! the UI never shows a plant for settings it has moved on from.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};

/// What a running job can see: whether it should stop, and where to report progress.
#[derive(Clone)]
pub(crate) struct JobContext {
    cancel: Arc<AtomicBool>,
    progress: Arc<AtomicU32>,
    notify: Arc<dyn Fn() + Send + Sync>,
}

impl JobContext {
    /// True once a newer job started or the job was cancelled: stop and return `None`.
    pub(crate) fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Reports progress as a fraction 0–1 (and wakes the UI).
    pub(crate) fn set_progress(&self, fraction: f32) {
        self.progress
            .store(fraction.clamp(0.0, 1.0).to_bits(), Ordering::Relaxed);
        (self.notify)();
    }
}

/// A job's end: its value, or why it has none.
pub(crate) type JobResult<T> = Result<T, String>;

struct Running {
    generation: u64,
    cancel: Arc<AtomicBool>,
    progress: Arc<AtomicU32>,
}

/// One kind of background job (growth, meshing, export), newest wins.
pub(crate) struct Worker<T> {
    name: String,
    generation: u64,
    running: Option<Running>,
    tx: Sender<(u64, JobResult<T>)>,
    rx: Receiver<(u64, JobResult<T>)>,
    notify: Arc<dyn Fn() + Send + Sync>,
    stale_dropped: u64,
    live: Arc<AtomicUsize>,
}

impl<T: Send + 'static> Worker<T> {
    /// A worker whose threads are called `name` (visible in debuggers and `top -H`).
    pub(crate) fn new(name: &str) -> Self {
        let (tx, rx) = channel();
        Self {
            name: name.to_string(),
            generation: 0,
            running: None,
            tx,
            rx,
            notify: Arc::new(|| {}),
            stale_dropped: 0,
            live: Arc::new(AtomicUsize::new(0)),
        }
    }

    /// Called from the job's thread on progress and when it ends (the editor asks egui to repaint).
    pub(crate) fn set_notify(&mut self, notify: Arc<dyn Fn() + Send + Sync>) {
        self.notify = notify;
    }

    /// Starts `job` on a new thread, cancelling the job before; returns its generation. `job`
    /// returns `None` when it saw the cancel flag. A panic inside it becomes an error result.
    pub(crate) fn start(
        &mut self,
        job: impl FnOnce(&JobContext) -> Option<JobResult<T>> + Send + 'static,
    ) -> Result<u64, String> {
        self.cancel();
        self.generation += 1;
        let generation = self.generation;
        let ctx = JobContext {
            cancel: Arc::new(AtomicBool::new(false)),
            progress: Arc::new(AtomicU32::new(0f32.to_bits())),
            notify: self.notify.clone(),
        };
        self.running = Some(Running {
            generation,
            cancel: ctx.cancel.clone(),
            progress: ctx.progress.clone(),
        });
        let tx = self.tx.clone();
        let live = self.live.clone();
        live.fetch_add(1, Ordering::SeqCst);
        let spawned = std::thread::Builder::new().name(self.name.clone()).spawn(move || {
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(&ctx)));
            let result = match outcome {
                Ok(Some(r)) => Some(r),
                Ok(None) => None,
                Err(panic) => Some(Err(format!("internal error (please report): {}", panic_text(&panic)))),
            };
            if let Some(r) = result {
                // The receiver may be gone (editor closed); nothing to do then.
                let _ = tx.send((generation, r));
            }
            live.fetch_sub(1, Ordering::SeqCst);
            (ctx.notify)();
        });
        if let Err(e) = spawned {
            self.live.fetch_sub(1, Ordering::SeqCst);
            self.running = None;
            return Err(format!("could not start a {} thread: {e}", self.name));
        }
        Ok(generation)
    }

    /// The newest job's result once it has arrived; results of older jobs are dropped.
    pub(crate) fn poll(&mut self) -> Option<JobResult<T>> {
        let mut newest = None;
        while let Ok((generation, result)) = self.rx.try_recv() {
            let current = self.running.as_ref().is_some_and(|r| r.generation == generation);
            if current {
                self.running = None;
                newest = Some(result);
            } else {
                self.stale_dropped += 1;
            }
        }
        newest
    }

    /// Whether a job is running whose result is still wanted.
    pub(crate) fn is_running(&self) -> bool {
        self.running.is_some()
    }

    /// The running job's progress (0–1), `None` when idle.
    pub(crate) fn progress(&self) -> Option<f32> {
        self.running
            .as_ref()
            .map(|r| f32::from_bits(r.progress.load(Ordering::Relaxed)))
    }

    /// Threads of this worker still running, cancelled ones included.
    pub(crate) fn live_threads(&self) -> usize {
        self.live.load(Ordering::SeqCst)
    }

    #[cfg(test)]
    /// Results that arrived from superseded or cancelled jobs and were dropped.
    pub(crate) fn stale_dropped(&self) -> u64 {
        self.stale_dropped
    }
}

impl<T> Worker<T> {
    /// Asks the running job to stop; its result, if it still sends one, is dropped.
    pub(crate) fn cancel(&mut self) {
        if let Some(r) = self.running.take() {
            r.cancel.store(true, Ordering::Relaxed);
        }
    }
}

impl<T> Drop for Worker<T> {
    fn drop(&mut self) {
        self.cancel();
    }
}

fn panic_text(panic: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = panic.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = panic.downcast_ref::<String>() {
        s.clone()
    } else {
        "a job panicked".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc::sync_channel;
    use std::time::{Duration, Instant};

    fn wait_for<T: Send + 'static>(w: &mut Worker<T>) -> Option<JobResult<T>> {
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(20) {
            if let Some(r) = w.poll() {
                return Some(r);
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        None
    }

    #[test]
    fn a_newer_job_cancels_the_older_and_its_result_is_dropped() {
        let mut w: Worker<&'static str> = Worker::new("test-job");
        let (release_tx, release_rx) = sync_channel::<()>(0);
        let (saw_cancel_tx, saw_cancel_rx) = channel();
        // The old job ignores cancellation until released, then sends a result anyway: the
        // worker must drop it.
        w.start(move |ctx| {
            release_rx.recv().unwrap();
            saw_cancel_tx.send(ctx.is_cancelled()).unwrap();
            Some(Ok("old"))
        })
        .unwrap();
        w.start(|_| Some(Ok("new"))).unwrap();
        release_tx.send(()).unwrap();
        assert!(saw_cancel_rx.recv().unwrap(), "the old job was told to stop");
        assert_eq!(wait_for(&mut w), Some(Ok("new")));
        // The old result may arrive after the new one; it is still dropped.
        std::thread::sleep(Duration::from_millis(20));
        assert_eq!(w.poll(), None);
        assert_eq!(w.stale_dropped(), 1);
        assert!(!w.is_running());
    }

    #[test]
    fn cancel_stops_a_job_and_nothing_arrives() {
        let mut w: Worker<u32> = Worker::new("test-job");
        let (done_tx, done_rx) = channel();
        w.start(move |ctx| {
            let mut n = 0;
            while !ctx.is_cancelled() {
                n += 1;
                ctx.set_progress(0.5);
                std::thread::sleep(Duration::from_millis(1));
            }
            done_tx.send(n).unwrap();
            None
        })
        .unwrap();
        std::thread::sleep(Duration::from_millis(10));
        assert!(w.is_running());
        assert_eq!(w.progress(), Some(0.5));
        w.cancel();
        assert!(!w.is_running());
        done_rx.recv_timeout(Duration::from_secs(10)).expect("the job stopped");
        let t0 = Instant::now();
        while w.live_threads() > 0 {
            assert!(t0.elapsed() < Duration::from_secs(10), "the cancelled thread ended");
            std::thread::sleep(Duration::from_millis(1));
        }
        assert_eq!(w.poll(), None);
        assert_eq!(w.progress(), None);
    }

    #[test]
    fn a_panicking_job_reports_an_error_and_the_thread_has_its_name() {
        let mut w: Worker<String> = Worker::new("sylva-test-named");
        w.start(|_| Some(Ok(std::thread::current().name().unwrap_or("").to_string())))
            .unwrap();
        assert_eq!(wait_for(&mut w), Some(Ok("sylva-test-named".into())));
        w.start(|_| panic!("boom")).unwrap();
        let r = wait_for(&mut w).unwrap();
        assert!(r.unwrap_err().contains("boom"));
    }
}
