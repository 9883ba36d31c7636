//! Progress of a long command on stderr, with the elapsed time and an estimate of the time
//! left (ETA: elapsed x remaining / done).
//!
//! On a terminal the progress is one line rewritten in place (`\r`), at most four times a
//! second. When stderr is a file or a pipe no `\r` is written: one full line at each tenth
//! of the work and one at the end, so a log stays readable.

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// A progress counter for `total` units of work (sine tests, communication steps).
pub struct Progress {
    label: String,
    unit: String,
    total: usize,
    start: Instant,
    terminal: bool,
    state: Mutex<State>,
}

struct State {
    last_print: Option<Instant>,
    last_tenth: usize,
    line_open: bool,
}

/// A duration as people read it: `850 ms`, `42 s`, `3 min 05 s`, `2 h 07 min`.
pub fn human(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 1.0 {
        format!("{:.0} ms", 1e3 * s)
    } else if s < 60.0 {
        format!("{s:.0} s")
    } else if s < 3600.0 {
        format!("{} min {:02} s", (s / 60.0) as u64, (s as u64) % 60)
    } else {
        format!(
            "{} h {:02} min",
            (s / 3600.0) as u64,
            ((s as u64) / 60) % 60
        )
    }
}

impl Progress {
    /// A counter printing `label: done/total unit ...` (stderr's kind decides the form).
    pub fn new(label: &str, unit: &str, total: usize) -> Progress {
        Progress::with_terminal(label, unit, total, std::io::stderr().is_terminal())
    }

    /// As [`Progress::new`], with the form chosen by the caller (for tests).
    pub fn with_terminal(label: &str, unit: &str, total: usize, terminal: bool) -> Progress {
        Progress {
            label: label.to_string(),
            unit: unit.to_string(),
            total,
            start: Instant::now(),
            terminal,
            state: Mutex::new(State {
                last_print: None,
                last_tenth: 0,
                line_open: false,
            }),
        }
    }

    /// The text of the progress after `done` units, `elapsed` after the start.
    pub fn text(&self, done: usize, elapsed: Duration) -> String {
        let total = self.total.max(1);
        let done = done.min(total);
        let pct = 100.0 * done as f64 / total as f64;
        let eta = if done == 0 {
            "ETA unknown".to_string()
        } else if done == total {
            "done".to_string()
        } else {
            let left = elapsed.as_secs_f64() * (total - done) as f64 / done as f64;
            format!("ETA {}", human(Duration::from_secs_f64(left)))
        };
        format!(
            "{}: {done}/{} {} ({pct:.0} %), {} elapsed, {eta}",
            self.label,
            self.total,
            self.unit,
            human(elapsed)
        )
    }

    /// Reports `done` units finished (from any thread).
    pub fn update(&self, done: usize) {
        let now = Instant::now();
        let mut st = self.state.lock().unwrap_or_else(|e| e.into_inner());
        let text = self.text(done, now - self.start);
        let mut err = std::io::stderr().lock();
        if self.terminal {
            let due = st
                .last_print
                .map_or(true, |t| now - t >= Duration::from_millis(250));
            if due || done >= self.total {
                let _ = write!(err, "\r{text}\x1b[K");
                let _ = err.flush();
                st.last_print = Some(now);
                st.line_open = true;
            }
        } else {
            let tenth = 10 * done.min(self.total) / self.total.max(1);
            if tenth > st.last_tenth || st.last_print.is_none() && done > 0 {
                st.last_tenth = tenth;
                st.last_print = Some(now);
                let _ = writeln!(err, "{text}");
            }
        }
    }

    /// A message line between progress updates (ends the terminal's progress line first).
    pub fn line(&self, message: &str) {
        let mut st = self.state.lock().unwrap_or_else(|e| e.into_inner());
        let mut err = std::io::stderr().lock();
        if st.line_open {
            let _ = writeln!(err);
            st.line_open = false;
        }
        let _ = writeln!(err, "{message}");
    }

    /// Ends the progress: the final count with the total time on its own line.
    pub fn finish(&self, done: usize) {
        let mut st = self.state.lock().unwrap_or_else(|e| e.into_inner());
        let text = self.text(done, self.start.elapsed());
        let mut err = std::io::stderr().lock();
        if self.terminal {
            let _ = writeln!(err, "\r{text}\x1b[K");
        } else if st.last_tenth < 10 || done < self.total {
            let _ = writeln!(err, "{text}");
        }
        st.line_open = false;
        st.last_tenth = 10;
    }
}
