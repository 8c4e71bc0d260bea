//! Work done off the frame thread: each job runs on a loader thread, its
//! result comes back by channel, and the frame thread takes it in
//! [`Jobs::finished`]. Jobs that replace each other (a preset switch, a
//! texture slot) carry a generation: a later request for the same
//! [`JobKey`] supersedes the earlier one, whose result is dropped however
//! late or early it arrives.

use std::collections::HashMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};

use crate::scene::TextureSlot;

/// Wakes whoever drives the workbench (the window's event loop, a test).
pub type Wake = Arc<dyn Fn() + Send + Sync>;

/// What a job replaces: the latest request per key wins.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JobKey {
    /// The scene: a preset switch, a model load, a preset or model reload.
    Scene,
    /// One texture slot of one material.
    Texture { material: usize, slot: TextureSlot },
    /// The texts of the files diagnostics point into.
    Sources,
    /// The environment map.
    Environment,
    /// A comparison pane's preset and programs.
    Pane(usize),
    /// The pickers' file lists, read again after a folder changed.
    Folders,
    /// The path field's completions (the latest text wins).
    Completions,
    /// A pass's portability warnings (the latest program's win).
    Portability(usize),
    /// The probe's shaders (the latest save's win).
    Probe,
}

/// A job's thread panicked: it has no result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JobPanicked {
    pub key: Option<JobKey>,
}

struct Finished<R> {
    key: Option<JobKey>,
    generation: u64,
    result: Result<R, JobPanicked>,
}

/// The loader threads' results, checked against the generations.
pub struct Jobs<R> {
    sender: Sender<Finished<R>>,
    receiver: Receiver<Finished<R>>,
    wake: Wake,
    next_generation: u64,
    /// The generation of each key's latest request.
    latest: HashMap<JobKey, u64>,
    /// Keys whose latest request has not come back yet.
    pending: HashMap<JobKey, u64>,
    in_flight: usize,
    stale_dropped: u64,
}

impl<R: Send + 'static> Jobs<R> {
    pub fn new(wake: Wake) -> Jobs<R> {
        let (sender, receiver) = channel();
        Jobs {
            sender,
            receiver,
            wake,
            next_generation: 0,
            latest: HashMap::new(),
            pending: HashMap::new(),
            in_flight: 0,
            stale_dropped: 0,
        }
    }

    /// Runs `work` on a loader thread; with a key, it supersedes every
    /// earlier job of that key. Returns the job's generation.
    pub fn spawn(
        &mut self,
        key: Option<JobKey>,
        work: impl FnOnce() -> R + Send + 'static,
    ) -> std::io::Result<u64> {
        self.next_generation += 1;
        let generation = self.next_generation;
        let sender = self.sender.clone();
        let wake = self.wake.clone();
        std::thread::Builder::new()
            .name("shadelab-loader".into())
            .spawn(move || {
                // A panic is a result too: the frame thread must not wait forever.
                let result = catch_unwind(AssertUnwindSafe(work)).map_err(|_| JobPanicked { key });
                let _ = sender.send(Finished {
                    key,
                    generation,
                    result,
                });
                wake();
            })?;
        self.in_flight += 1;
        if let Some(key) = key {
            self.latest.insert(key, generation);
            self.pending.insert(key, generation);
        }
        Ok(generation)
    }

    /// Makes every running job of `key` stale without starting another
    /// (the slot was cleared on the frame thread, say).
    pub fn supersede(&mut self, key: JobKey) {
        self.supersede_where(|k| *k == key);
    }

    /// [`Jobs::supersede`] for every key that `which` accepts.
    pub fn supersede_where(&mut self, which: impl Fn(&JobKey) -> bool) {
        self.next_generation += 1;
        let generation = self.next_generation;
        for (key, latest) in self.latest.iter_mut().filter(|(k, _)| which(k)) {
            *latest = generation;
            self.pending.remove(key);
        }
    }

    /// The results that came back since the last call and are still
    /// current, in arrival order; stale ones are dropped and counted.
    pub fn finished(&mut self) -> Vec<Result<R, JobPanicked>> {
        let mut out = Vec::new();
        while let Ok(f) = self.receiver.try_recv() {
            self.in_flight = self.in_flight.saturating_sub(1);
            if let Some(key) = f.key {
                if self.latest.get(&key) != Some(&f.generation) {
                    self.stale_dropped += 1;
                    log::debug!("dropped a superseded {key:?} result");
                    continue;
                }
                self.pending.remove(&key);
            }
            out.push(f.result);
        }
        out
    }

    /// Jobs started whose results have not been taken yet (stale ones too).
    pub fn in_flight(&self) -> usize {
        self.in_flight
    }

    /// Whether the latest request of a key that `which` accepts is running.
    pub fn pending(&self, which: impl Fn(&JobKey) -> bool) -> bool {
        self.pending.keys().any(which)
    }

    /// Results dropped because a later request superseded them.
    pub fn stale_dropped(&self) -> u64 {
        self.stale_dropped
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    fn drain(jobs: &mut Jobs<u32>) -> Vec<u32> {
        let start = Instant::now();
        let mut out = Vec::new();
        while jobs.in_flight() > 0 {
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "jobs never finished"
            );
            std::thread::sleep(Duration::from_millis(5));
            out.extend(jobs.finished().into_iter().map(Result::unwrap));
        }
        out
    }

    #[test]
    fn a_later_request_supersedes_an_earlier_one_that_finishes_last() {
        let mut jobs: Jobs<u32> = Jobs::new(Arc::new(|| {}));
        jobs.spawn(Some(JobKey::Scene), || {
            std::thread::sleep(Duration::from_millis(200));
            1
        })
        .unwrap();
        jobs.spawn(Some(JobKey::Scene), || 2).unwrap();
        // Another key is not affected.
        jobs.spawn(Some(JobKey::Sources), || 3).unwrap();
        assert!(jobs.pending(|k| *k == JobKey::Scene));
        let mut got = drain(&mut jobs);
        got.sort();
        assert_eq!(got, [2, 3]);
        assert_eq!(jobs.stale_dropped(), 1);
        assert!(!jobs.pending(|_| true));
    }

    #[test]
    fn superseded_without_a_new_job_and_panics_come_back() {
        let mut jobs: Jobs<u32> = Jobs::new(Arc::new(|| {}));
        let slot = JobKey::Texture {
            material: 0,
            slot: TextureSlot::Diffuse,
        };
        jobs.spawn(Some(slot), || 7).unwrap();
        jobs.supersede(slot);
        assert!(!jobs.pending(|_| true));
        assert_eq!(drain(&mut jobs), Vec::<u32>::new());
        assert_eq!(jobs.stale_dropped(), 1);

        jobs.spawn(None, || panic!("a loader bug")).unwrap();
        let start = Instant::now();
        let mut results = Vec::new();
        while results.is_empty() {
            assert!(start.elapsed() < Duration::from_secs(30));
            std::thread::sleep(Duration::from_millis(5));
            results = jobs.finished();
        }
        assert_eq!(results, [Err(JobPanicked { key: None })]);
        assert_eq!(jobs.in_flight(), 0);
    }
}
