//! The CLI's view of pipeline progress: on a terminal, a spinner with the stage and, where
//! the stage counts, "done/total" with an ETA; when piped, one line per stage on stderr;
//! nothing with `--quiet`. Messages (repair steps, warnings) are printed above the bar.
//! With `TESSERA_TIMINGS=1` in the environment, the wall time of each stage is printed on
//! stderr when the job ends (even with `--quiet`): the benchmarks' per-stage breakdown.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::Instant;
use tessera_pipeline::{Level, Stage};

/// Terminal progress for pipeline jobs.
pub struct TermProgress {
    bar: Option<indicatif::ProgressBar>,
    quiet: bool,
    start: Instant,
    piped_stage: Mutex<Option<Stage>>,
    /// `TESSERA_TIMINGS`: the stages seen so far and when each began.
    timings: Option<Mutex<Vec<(Stage, Instant)>>>,
}

impl TermProgress {
    /// A reporter: a bar on a terminal, lines when piped, silent when `quiet`.
    pub fn new(quiet: bool) -> Self {
        let bar = if !quiet && std::io::stderr().is_terminal() {
            let b = indicatif::ProgressBar::new_spinner();
            b.enable_steady_tick(std::time::Duration::from_millis(120));
            Some(b)
        } else {
            None
        };
        TermProgress {
            bar,
            quiet,
            start: Instant::now(),
            piped_stage: Mutex::new(None),
            timings: std::env::var_os("TESSERA_TIMINGS")
                .is_some_and(|v| v != "0")
                .then(|| Mutex::new(Vec::new())),
        }
    }
    /// Prints a line (unless quiet).
    pub fn say(&self, line: &str) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(b) => b.println(line),
            None => eprintln!("{line}"),
        }
    }
    /// Ends the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
        if let Some(t) = &self.timings {
            let t = t.lock().unwrap_or_else(|e| e.into_inner());
            let end = Instant::now();
            let mut line = String::from("timings:");
            for (i, (stage, began)) in t.iter().enumerate() {
                let until = t.get(i + 1).map_or(end, |n| n.1);
                line += &format!(" {:?} {:.3} s,", stage, (until - *began).as_secs_f64());
            }
            line += &format!(" total {:.3} s", (end - self.start).as_secs_f64());
            eprintln!("{}", line.to_lowercase());
        }
    }
    /// Seconds since start.
    pub fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

impl tessera_pipeline::Progress for TermProgress {
    fn stage(&self, stage: Stage) {
        if let Some(t) = &self.timings {
            t.lock()
                .unwrap_or_else(|e| e.into_inner())
                .push((stage, Instant::now()));
        }
        // The binary owns the allocator policy: between stages, the big temporaries of the
        // last one are gone, so their free pages go back to the system (resident memory
        // follows what is live). Libraries never do this themselves.
        tessera_mesh::memory::release_free_memory();
        if self.bar.is_none() && !self.quiet {
            eprintln!("{}…", stage.verb());
        }
        if let Some(b) = &self.bar {
            b.set_style(indicatif::ProgressStyle::default_spinner());
            b.set_length(0);
            b.set_position(0);
            b.set_message(stage.verb().to_string());
        }
    }
    fn count(&self, stage: Stage, done: u64, total: u64) {
        if let Some(b) = &self.bar {
            if b.length() != Some(total) {
                if let Ok(style) = indicatif::ProgressStyle::with_template(
                    "{spinner} {msg} {pos}/{len} [{elapsed_precise}, ETA {eta}]",
                ) {
                    b.set_style(style);
                }
                b.set_length(total);
                b.set_message(stage.verb().to_string());
            }
            b.set_position(done);
        } else if !self.quiet {
            // Piped: one line per stage that counts, when it ends.
            let mut last = self.piped_stage.lock().unwrap_or_else(|e| e.into_inner());
            if done == total && *last != Some(stage) {
                *last = Some(stage);
                eprintln!("{} {done}/{total} ({:.2} s)", stage.verb(), self.elapsed());
            }
        }
    }
    fn message(&self, level: Level, text: &str) {
        match level {
            Level::Info => self.say(text),
            Level::Warning => self.say(&format!("warning: {text}")),
        }
    }
}
