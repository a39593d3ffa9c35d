//! Watching a cut while it runs: progress counts and a cancellation check.
//!
//! The unit of work is a *surface cut*: one cutting surface through one cell (a plane of a
//! `slabs` set through the whole model, or through one slab of an earlier set). Before each
//! family of a cutting set the cut announces how many surface cuts it will do (cells so far ×
//! surfaces of the family) and counts them as they finish, from the worker threads.
//!
//! Guarantees: the observer is told `done ≤ total` and `done` never decreases within one
//! family; once [`CutObserver::cancelled`] answers true the cut returns
//! [`CutError::Cancelled`] before its next surface cut (and between stages), within the time
//! of one surface cut. A cut that is never cancelled gives the same result observed or not.
//! Cost: two atomic operations and one observer call per surface cut.

use crate::CutError;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

/// Told about a running cut; called from several threads at once, so implementations must
/// be cheap and thread-safe. Every method has a no-op default.
///
/// ```
/// use std::sync::atomic::{AtomicBool, Ordering};
/// struct Stop(AtomicBool);
/// impl tessera_cut::CutObserver for Stop {
///     fn cancelled(&self) -> bool {
///         self.0.load(Ordering::Relaxed)
///     }
/// }
/// let mesh = tessera_mesh::demo::cube(10.0);
/// let sets = [tessera_cut::CutSet::parse("slabs", "z:4").unwrap()];
/// let stop = Stop(AtomicBool::new(true));
/// let r = tessera_cut::cut_observed(&mesh, &sets, &Default::default(), &stop);
/// assert_eq!(r.unwrap_err(), tessera_cut::CutError::Cancelled);
/// ```
pub trait CutObserver: Sync {
    /// Cutting set `set` (0-based): `done` of `total` surface cuts of its current family are
    /// finished.
    fn progress(&self, _set: usize, _done: u64, _total: u64) {}
    /// Whether the cut should stop now.
    fn cancelled(&self) -> bool {
        false
    }
}

/// An observer that watches nothing (what [`crate::cut`] uses).
#[derive(Clone, Copy, Debug, Default)]
pub struct Unobserved;

impl CutObserver for Unobserved {}

/// The cut's side of an observer: the counts of the family being cut.
pub(crate) struct Watch<'a> {
    observer: &'a dyn CutObserver,
    set: AtomicUsize,
    done: AtomicU64,
    total: AtomicU64,
}

impl<'a> Watch<'a> {
    pub(crate) fn new(observer: &'a dyn CutObserver) -> Self {
        Watch {
            observer,
            set: AtomicUsize::new(0),
            done: AtomicU64::new(0),
            total: AtomicU64::new(0),
        }
    }

    /// A family of set `set` begins: `total` surface cuts to come.
    pub(crate) fn begin(&self, set: usize, total: u64) {
        self.set.store(set, Ordering::Relaxed);
        self.done.store(0, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
        self.observer.progress(set, 0, total);
    }

    /// One surface cut finished (a retried family may count more than announced: clamped).
    pub(crate) fn tick(&self) {
        let total = self.total.load(Ordering::Relaxed);
        let done = (self.done.fetch_add(1, Ordering::Relaxed) + 1).min(total);
        self.observer
            .progress(self.set.load(Ordering::Relaxed), done, total);
    }

    /// [`CutError::Cancelled`] once the observer asks to stop.
    pub(crate) fn check(&self) -> Result<(), CutError> {
        if self.observer.cancelled() {
            Err(CutError::Cancelled)
        } else {
            Ok(())
        }
    }
}
