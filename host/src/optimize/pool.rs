//! Parallel evaluation on one machine: a pool of threads, each with its own copy of the FMU
//! (opened from the packaged .fmu by the Rust host) and its own instance, reused from one
//! design to the next. Results are placed by case index, so a batch gives the same outcomes
//! whatever the number of threads and whichever thread ran which case.
//!
//! A watchdog keeps a batch from hanging: a case still inside one FMI call at twice the
//! problem's time limit (plus 10 s) is recorded as a timeout, its thread is abandoned (its
//! late result ignored) and a new thread with a new copy of the FMU takes its place.

use super::inputs;
use super::problem::check::{SeedTarget, Setup};
use super::worker::{Case, EvalStatus, Outcome, RunInputs, Worker};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Evaluates batches of cases; `done` is called as each case finishes (for progress).
pub trait Evaluator {
    fn evaluate(&mut self, cases: &[Case], done: &mut dyn FnMut(usize, &Outcome)) -> Vec<Outcome>;
    /// How many cases run at once.
    fn workers(&self) -> usize;
}

/// Input rows on the communication grid (row k at point k).
pub type Rows = Arc<Vec<Vec<f64>>>;

/// The input rows of each road seed, computed once.
pub struct InputCache {
    setup: Arc<Setup>,
    pub times: Arc<Vec<f64>>,
    series: Mutex<HashMap<Option<u64>, Rows>>,
}

impl InputCache {
    pub fn new(setup: Arc<Setup>) -> Self {
        let times = Arc::new(inputs::grid(setup.start, setup.stop, setup.step));
        Self {
            setup,
            times,
            series: Mutex::new(HashMap::new()),
        }
    }

    /// The road seed a case uses, if its seed goes to the problem's road.
    pub fn road_seed(&self, case: &Case) -> Option<u64> {
        match (&self.setup.seed_target, case.seed) {
            (Some(SeedTarget::Road), Some(seed)) => Some(seed.max(0.0) as u64),
            _ => None,
        }
    }

    pub fn rows(&self, case: &Case) -> Rows {
        let seed = self.road_seed(case);
        let mut map = self.series.lock().unwrap_or_else(|p| p.into_inner());
        Arc::clone(
            map.entry(seed)
                .or_insert_with(|| Arc::new(inputs::series(&self.setup, &self.times, seed))),
        )
    }
}

struct Job {
    batch: u64,
    index: usize,
    case: Case,
}

struct Done {
    batch: u64,
    worker: usize,
    index: usize,
    outcome: Outcome,
}

/// What the watchdog knows of one thread.
struct Slot {
    busy: Arc<Mutex<Option<(usize, Instant)>>>,
    abandoned: Arc<AtomicBool>,
}

pub struct ThreadPool {
    setup: Arc<Setup>,
    cache: Arc<InputCache>,
    jobs: Option<Sender<Job>>,
    queue: Arc<Mutex<Receiver<Job>>>,
    results_tx: Sender<Done>,
    results: Receiver<Done>,
    slots: Vec<Slot>,
    threads: usize,
    batch: u64,
    /// Set when a worker found snapshot reuse invalid.
    pub snapshot_rejected: Arc<AtomicBool>,
}

impl ThreadPool {
    pub fn new(setup: Arc<Setup>, cache: Arc<InputCache>, threads: usize) -> Self {
        let (jobs, queue) = mpsc::channel();
        let (results_tx, results) = mpsc::channel();
        let mut pool = Self {
            setup,
            cache,
            jobs: Some(jobs),
            queue: Arc::new(Mutex::new(queue)),
            results_tx,
            results,
            slots: Vec::new(),
            threads: threads.max(1),
            batch: 0,
            snapshot_rejected: Arc::new(AtomicBool::new(false)),
        };
        for id in 0..pool.threads {
            let slot = pool.spawn(id);
            pool.slots.push(slot);
        }
        pool
    }

    fn spawn(&self, id: usize) -> Slot {
        let busy = Arc::new(Mutex::new(None));
        let abandoned = Arc::new(AtomicBool::new(false));
        let (setup, cache, queue, results) = (
            Arc::clone(&self.setup),
            Arc::clone(&self.cache),
            Arc::clone(&self.queue),
            self.results_tx.clone(),
        );
        let (busy_w, abandoned_w, rejected) = (
            Arc::clone(&busy),
            Arc::clone(&abandoned),
            Arc::clone(&self.snapshot_rejected),
        );
        std::thread::Builder::new()
            .name(format!("optimize-{id}"))
            .spawn(move || {
                let mut worker = Worker::open(&setup);
                loop {
                    let job = match queue.lock().unwrap_or_else(|p| p.into_inner()).recv() {
                        Ok(job) => job,
                        Err(_) => return,
                    };
                    *busy_w.lock().unwrap_or_else(|p| p.into_inner()) =
                        Some((job.index, Instant::now()));
                    let outcome = evaluate_one(&mut worker, &setup, &cache, &job.case);
                    if worker.as_ref().is_ok_and(Worker::snapshot_rejected) {
                        rejected.store(true, Ordering::Relaxed);
                    }
                    *busy_w.lock().unwrap_or_else(|p| p.into_inner()) = None;
                    if abandoned_w.load(Ordering::Relaxed) {
                        return;
                    }
                    if results
                        .send(Done {
                            batch: job.batch,
                            worker: id,
                            index: job.index,
                            outcome,
                        })
                        .is_err()
                    {
                        return;
                    }
                }
            })
            .expect("spawn an evaluation thread");
        Slot { busy, abandoned }
    }
}

/// One case on a thread's worker; a panic or an FMU that cannot be opened is a failed case.
fn evaluate_one(
    worker: &mut Result<Worker, String>,
    setup: &Setup,
    cache: &InputCache,
    case: &Case,
) -> Outcome {
    let started = Instant::now();
    let w = match worker {
        Ok(w) => w,
        Err(message) => {
            return Outcome::failed(
                setup.measures.len(),
                EvalStatus::Failed,
                message.clone(),
                0.0,
            );
        }
    };
    let rows = cache.rows(case);
    let run_inputs = RunInputs {
        times: &cache.times,
        values: &rows,
    };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        w.evaluate(setup, &run_inputs, case, false).0
    })) {
        Ok(outcome) => outcome,
        Err(panic) => {
            w.discard_instance();
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Outcome::failed(
                setup.measures.len(),
                EvalStatus::Failed,
                format!("panic in the evaluation: {what}"),
                started.elapsed().as_secs_f64(),
            )
        }
    }
}

impl Evaluator for ThreadPool {
    fn workers(&self) -> usize {
        self.threads
    }

    fn evaluate(&mut self, cases: &[Case], done: &mut dyn FnMut(usize, &Outcome)) -> Vec<Outcome> {
        let mut outcomes: Vec<Option<Outcome>> = vec![None; cases.len()];
        let Some(jobs) = &self.jobs else {
            return Vec::new();
        };
        self.batch += 1;
        for (index, case) in cases.iter().enumerate() {
            // The receiving threads live as long as the pool.
            let _ = jobs.send(Job {
                batch: self.batch,
                index,
                case: case.clone(),
            });
        }
        let hung_after = Duration::from_secs_f64(2.0 * self.setup.time_limit + 10.0);
        let mut remaining = cases.len();
        while remaining > 0 {
            match self.results.recv_timeout(Duration::from_millis(200)) {
                Ok(Done {
                    batch,
                    worker,
                    index,
                    outcome,
                }) => {
                    let stale =
                        batch != self.batch || self.slots[worker].abandoned.load(Ordering::Relaxed);
                    if stale || outcomes[index].is_some() {
                        continue;
                    }
                    done(index, &outcome);
                    outcomes[index] = Some(outcome);
                    remaining -= 1;
                }
                Err(RecvTimeoutError::Timeout) => {
                    for id in 0..self.slots.len() {
                        let busy = *self.slots[id]
                            .busy
                            .lock()
                            .unwrap_or_else(|p| p.into_inner());
                        let Some((index, since)) = busy else { continue };
                        if since.elapsed() < hung_after
                            || self.slots[id].abandoned.load(Ordering::Relaxed)
                        {
                            continue;
                        }
                        self.slots[id].abandoned.store(true, Ordering::Relaxed);
                        let outcome = Outcome::failed(
                            self.setup.measures.len(),
                            EvalStatus::Timeout,
                            format!(
                                "hung inside an FMI call for more than {} s; its thread was abandoned",
                                hung_after.as_secs()
                            ),
                            since.elapsed().as_secs_f64(),
                        );
                        if outcomes[index].is_none() {
                            done(index, &outcome);
                            outcomes[index] = Some(outcome);
                            remaining -= 1;
                        }
                        let replacement = self.spawn(id);
                        self.slots[id] = replacement;
                    }
                }
                Err(RecvTimeoutError::Disconnected) => break,
            }
        }
        outcomes
            .into_iter()
            .map(|o| {
                o.unwrap_or_else(|| {
                    Outcome::failed(
                        self.setup.measures.len(),
                        EvalStatus::Failed,
                        "lost by the pool".into(),
                        0.0,
                    )
                })
            })
            .collect()
    }
}

impl Drop for ThreadPool {
    fn drop(&mut self) {
        // Closing the queue ends every thread after its current case.
        self.jobs = None;
    }
}
