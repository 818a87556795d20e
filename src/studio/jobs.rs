//! The studio's background jobs: reading a voice line's media (length, lip-sync curve, waveform)
//! and exports run on threads so the UI never waits; their results come back over channels and
//! [`StudioState`](super::StudioState) takes them in each tick. Imports only `media`.

use std::sync::Mutex;
use std::sync::mpsc::{Receiver, TryRecvError};

use super::media::{Media, MediaKey};

/// What a finished job sent back.
#[expect(clippy::large_enum_variant, reason = "one per finished job, moved once; boxing buys nothing")]
pub enum JobResult {
    /// The media of the document whose key this is.
    Media {
        /// The document's media key when the job started.
        key: MediaKey,
        /// The media, or why they could not be read.
        result: Result<Media, String>,
    },
    /// An export: what was written, or why it failed.
    Export(Result<String, String>),
}

/// A running job. (A `Receiver` is `Send` but not `Sync`, and a resource must be both: the
/// mutex is only ever locked by the owner.)
enum Job {
    Media { key: MediaKey, rx: Mutex<Receiver<Result<Media, String>>> },
    Export { rx: Mutex<Receiver<Result<String, String>>> },
}

/// The running jobs, oldest first.
#[derive(Default)]
pub struct Jobs {
    running: Vec<Job>,
}

impl Jobs {
    /// Whether any job runs.
    pub fn busy(&self) -> bool {
        !self.running.is_empty()
    }

    /// Whether media are being read.
    pub fn loading_media(&self) -> bool {
        self.running.iter().any(|j| matches!(j, Job::Media { .. }))
    }

    /// Reads media on a thread for the document with `key`; a media job already running is
    /// dropped (its document is gone).
    pub fn spawn_media(&mut self, key: MediaKey, work: impl FnOnce() -> Result<Media, String> + Send + 'static) {
        self.running.retain(|j| !matches!(j, Job::Media { .. }));
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(work());
        });
        self.running.push(Job::Media { key, rx: Mutex::new(rx) });
    }

    /// Runs an export on a thread.
    pub fn spawn_export(&mut self, work: impl FnOnce() -> Result<String, String> + Send + 'static) {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(work());
        });
        self.running.push(Job::Export { rx: Mutex::new(rx) });
    }

    /// A finished job's result, without waiting (`None`: none has finished).
    pub fn poll(&mut self) -> Option<JobResult> {
        for i in 0..self.running.len() {
            let finished = match &self.running[i] {
                Job::Media { key, rx } => try_take(rx, "media reader").map(|result| JobResult::Media { key: key.clone(), result }),
                Job::Export { rx } => try_take(rx, "export").map(JobResult::Export),
            };
            if finished.is_some() {
                self.running.remove(i);
                return finished;
            }
        }
        None
    }

    /// The oldest job's result, waiting for it (`None`: no job runs).
    pub fn wait(&mut self) -> Option<JobResult> {
        if self.running.is_empty() {
            return None;
        }
        Some(match self.running.remove(0) {
            Job::Media { key, rx } => JobResult::Media { key, result: take(&rx, "media reader") },
            Job::Export { rx } => JobResult::Export(take(&rx, "export")),
        })
    }
}

/// Takes a job's result if it is there (a hang-up is an error result).
fn try_take<T>(rx: &Mutex<Receiver<Result<T, String>>>, what: &str) -> Option<Result<T, String>> {
    let rx = rx.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    match rx.try_recv() {
        Ok(result) => Some(result),
        Err(TryRecvError::Empty) => None,
        Err(TryRecvError::Disconnected) => Some(Err(format!("the {what} stopped unexpectedly"))),
    }
}

/// Waits for a job's result.
fn take<T>(rx: &Mutex<Receiver<Result<T, String>>>, what: &str) -> Result<T, String> {
    let rx = rx.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    rx.recv().unwrap_or_else(|_| Err(format!("the {what} stopped unexpectedly")))
}
