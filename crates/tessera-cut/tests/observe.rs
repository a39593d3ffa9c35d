//! The cut observer: counts per family that reach their totals, and cancellation that stops
//! a long cut promptly.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use tessera_cut::{cut, cut_observed, CutError, CutObserver, CutOptions, CutSet};
use tessera_mesh::demo;

#[derive(Default)]
struct Record {
    /// (set, done, total) as reported.
    calls: Mutex<Vec<(usize, u64, u64)>>,
    /// Cancel once this many surface cuts are done (0: never).
    stop_after: u64,
    done: AtomicU64,
}

impl CutObserver for Record {
    fn progress(&self, set: usize, done: u64, total: u64) {
        self.done.store(done, Ordering::Relaxed);
        self.calls.lock().unwrap().push((set, done, total));
    }
    fn cancelled(&self) -> bool {
        self.stop_after > 0 && self.done.load(Ordering::Relaxed) >= self.stop_after
    }
}

#[test]
fn counts_reach_each_familys_total_and_the_result_is_unchanged() {
    let m = demo::torus(20.0, 6.0, 48);
    let sets = [
        CutSet::parse("slabs", "z:4").unwrap(),
        CutSet::parse("radial", "z:3").unwrap(),
    ];
    let rec = Record::default();
    let watched = cut_observed(&m, &sets, &CutOptions::default(), &rec).unwrap();
    let plain = cut(&m, &sets, &CutOptions::default()).unwrap();
    assert_eq!(watched.pieces.len(), plain.pieces.len());
    let calls = rec.calls.lock().unwrap().clone();
    // set 0: 3 planes through the whole model; set 1: 3 wedge planes through each of 4 slabs
    for (set, total) in [(0, 3), (1, 12)] {
        let mine: Vec<_> = calls.iter().filter(|c| c.0 == set).collect();
        assert!(mine.iter().all(|c| c.2 == total && c.1 <= c.2), "{mine:?}");
        assert!(mine.iter().any(|c| c.1 == total), "set {set}: {mine:?}");
    }
}

#[test]
fn a_cancelled_cut_stops_within_a_few_surfaces() {
    let m = demo::torus(20.0, 6.0, 96);
    let sets = [CutSet::parse("slabs", "z:400").unwrap()];
    let rec = Record {
        stop_after: 5,
        ..Record::default()
    };
    let e = cut_observed(&m, &sets, &CutOptions::default(), &rec).unwrap_err();
    assert_eq!(e, CutError::Cancelled);
    // Stopped at the next surface cut (each worker thread may finish the one it was on).
    let last = rec.calls.lock().unwrap().last().copied().unwrap();
    assert!(
        last.1 < 5 + 2 * rayon::current_num_threads() as u64,
        "{last:?}"
    );
}
