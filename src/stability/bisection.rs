//! The search every stability question shares: the largest dt at which a yes/no question of dt
//! is answered yes, asking its next question ahead on an idle core.

use std::sync::atomic::{AtomicU8, Ordering};

/// The largest dt at which `stable` holds, by doubling or halving from `start` to bracket it,
/// then bisection to `relative`; `Some(0)` if unstable down to 2⁻⁴⁰·start, `None` if stable
/// up to 2⁴⁰·start. Shared by the theory and the measured search. Unstable at `start`, it asks
/// first just below it, (1 − `relative`/2)·start: a start at the limit (the measured search starts
/// at theory's) is then found with two questions, not some twenty that each run a full trial;
/// unstable there too, the search goes on from `start` as if it had not asked.
///
/// Each dt asked about is tried beside the dt the search will ask about next if this one is
/// stable: by a core that would otherwise idle, which takes that question up (rayon's work
/// stealing) and drops it as soon as `stable` can tell from its `abandoned` argument that the
/// first answer was "unstable"; on the same core, after the first, only if it is wanted. `stable`
/// may return `None` only after `abandoned()` has returned true, and must give one answer for one
/// dt. Then the answers the search uses, in their order, and so the result, are those of one
/// question at a time; `stable` is also called, ahead, at dts whose answers go unused (at most
/// one per answer used).
pub fn bisect(
    stable: impl Fn(f64, &dyn Fn() -> bool) -> Option<bool> + Sync,
    start: f64,
    relative: f64,
) -> Option<f64> {
    let mut known = None;
    let mut search = Search {
        start,
        relative,
        phase: Phase::Start,
    };
    loop {
        let dt = match search.next() {
            Err(found) => return found,
            Ok(dt) => dt,
        };
        let ahead = search.after(dt, true).next().ok();
        let is_stable = match known.take() {
            Some((at, is_stable)) if at == dt => is_stable,
            _ => {
                // 0 while the question at dt is open, then 1 if stable and 2 if not.
                let answer = AtomicU8::new(0);
                let unwanted = || answer.load(Ordering::Relaxed) == 2;
                let (is_stable, next) = rayon::join(
                    || {
                        let is_stable = stable(dt, &|| false).expect("never abandoned");
                        answer.store(if is_stable { 1 } else { 2 }, Ordering::Relaxed);
                        is_stable
                    },
                    || {
                        let ahead = ahead.filter(|_| !unwanted())?;
                        Some((ahead, stable(ahead, &unwanted)?))
                    },
                );
                if is_stable {
                    known = next;
                }
                is_stable
            }
        };
        search = search.after(dt, is_stable);
    }
}

/// Where a [`bisect`] stands.
#[derive(Clone, Copy)]
struct Search {
    start: f64,
    relative: f64,
    phase: Phase,
}

#[derive(Clone, Copy)]
enum Phase {
    /// Nothing asked yet: `start` comes first.
    Start,
    /// Stable at `lo` and below: doubling.
    Up { lo: f64 },
    /// Unstable at `start`: just below it next.
    Beside,
    /// Unstable at `hi`: halving.
    Down { hi: f64 },
    /// Stable at `lo`, unstable at `hi`: bisecting.
    Between { lo: f64, hi: f64 },
}

impl Search {
    /// The next dt to ask about, or the search's result.
    fn next(&self) -> Result<f64, Option<f64>> {
        let Self {
            start, relative, ..
        } = *self;
        match self.phase {
            Phase::Start => Ok(start),
            Phase::Beside => Ok(beside(start, relative)),
            Phase::Up { lo } if lo > start * 2f64.powi(40) => Err(None),
            Phase::Up { lo } => Ok(2.0 * lo),
            Phase::Down { hi } if hi < start * 2f64.powi(-40) || hi / 2.0 == 0.0 => Err(Some(0.0)),
            Phase::Down { hi } => Ok(hi / 2.0),
            Phase::Between { lo, hi } => {
                let mid = (lo + hi) / 2.0;
                // Narrow enough unless wider than asked (so a NaN tolerance ends it), or no double
                // left between them once mid is one of them.
                let wide =
                    (hi - lo).partial_cmp(&(relative * hi)) == Some(std::cmp::Ordering::Greater);
                if !wide || mid <= lo || mid >= hi {
                    Err(Some(lo))
                } else {
                    Ok(mid)
                }
            }
        }
    }

    /// The search once `dt` (what [`Search::next`] asked) is known to be `stable` or not.
    fn after(self, dt: f64, stable: bool) -> Self {
        let phase = match (self.phase, stable) {
            (Phase::Start | Phase::Up { .. }, true) => Phase::Up { lo: dt },
            // Only where just below is a dt of its own (not for a tolerance of 0 or NaN).
            (Phase::Start, false) if beside(self.start, self.relative) < self.start => {
                Phase::Beside
            }
            (Phase::Beside, true) => Phase::Between {
                lo: dt,
                hi: self.start,
            },
            (Phase::Beside, false) => Phase::Down { hi: self.start },
            (Phase::Start | Phase::Down { .. }, false) => Phase::Down { hi: dt },
            (Phase::Up { lo }, false) => Phase::Between { lo, hi: dt },
            (Phase::Down { hi }, true) => Phase::Between { lo: dt, hi },
            (Phase::Between { hi, .. }, true) => Phase::Between { lo: dt, hi },
            (Phase::Between { lo, .. }, false) => Phase::Between { lo, hi: dt },
        };
        Self { phase, ..self }
    }
}

/// The dt just below `start` a search asks about when `start` is unstable: within half the
/// tolerance, so that the two bracket the limit narrowly enough whatever the rounding; positive.
fn beside(start: f64, relative: f64) -> f64 {
    if relative > 0.0 && relative < 1.0 {
        start * (1.0 - relative / 2.0)
    } else {
        start
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bisection as it was written before it asked ahead, one question at a time: the
    /// oracle for the one that does. Returns what it found and the dts it asked, in order.
    fn one_at_a_time(
        stable: impl Fn(f64) -> bool,
        start: f64,
        relative: f64,
    ) -> (Option<f64>, Vec<f64>) {
        let mut asked = Vec::new();
        let mut ask = |dt: f64| {
            asked.push(dt);
            stable(dt)
        };
        let found = 'search: {
            let (mut lo, mut hi) = if ask(start) {
                let mut lo = start;
                loop {
                    if lo > start * 2f64.powi(40) {
                        break 'search None;
                    }
                    if !ask(2.0 * lo) {
                        break (lo, 2.0 * lo);
                    }
                    lo *= 2.0;
                }
            } else if relative > 0.0 && relative < 1.0 && ask(start * (1.0 - relative / 2.0)) {
                (start * (1.0 - relative / 2.0), start)
            } else {
                let mut hi = start;
                loop {
                    if hi < start * 2f64.powi(-40) || hi / 2.0 == 0.0 {
                        break 'search Some(0.0);
                    }
                    if ask(hi / 2.0) {
                        break (hi / 2.0, hi);
                    }
                    hi /= 2.0;
                }
            };
            while (hi - lo) > relative * hi {
                let mid = (lo + hi) / 2.0;
                if mid <= lo || mid >= hi {
                    break;
                }
                if ask(mid) { lo = mid } else { hi = mid }
            }
            Some(lo)
        };
        (found, asked)
    }

    /// The bisection that asks ahead on another core finds, to the bit, what the one-at-a-time
    /// search finds, with the same answers in the same order, however the questions asked ahead
    /// are shared out or dropped: for limits, for answers that are no limit at all (stable at
    /// some dts and not at others nearby), when it ends stable everywhere or nowhere, and for
    /// tolerances of 0 and NaN.
    #[test]
    fn bisection_asking_ahead_finds_what_one_question_at_a_time_finds() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let below = |limit: f64| move |dt: f64| dt <= limit;
        // Stable or not by the bits of dt: a search still ends, somewhere.
        let scattered =
            |dt: f64| !(dt.to_bits().wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 61).is_multiple_of(3);
        type Stable = Box<dyn Fn(f64) -> bool + Sync>;
        let cases: Vec<(Stable, f64, f64)> = vec![
            (Box::new(below(0.3)), 1.0, 1e-6),
            (Box::new(below(0.3)), 0.3 * (1.0 + 1e-7), 1e-6),
            (Box::new(below(0.3)), 0.001, 1e-9),
            (Box::new(below(1.7e-4)), 6e-8, 1e-6),
            (Box::new(below(5.0)), 5.0, 1e-6),
            (Box::new(below(f64::INFINITY)), 1.0, 1e-6),
            (Box::new(below(0.0)), 1.0, 1e-6),
            (Box::new(below(0.3)), 1.0, 0.0),
            (Box::new(below(0.3)), 1.0, f64::NAN),
            (Box::new(scattered), 1.0, 1e-6),
            (Box::new(scattered), 3e-5, 1e-12),
        ];
        for (stable, start, relative) in &cases {
            let (expected, asked) = one_at_a_time(stable, *start, *relative);
            let called = std::sync::Mutex::new(Vec::new());
            let found = pool.install(|| {
                bisect(
                    |dt, abandoned| {
                        called.lock().unwrap().push(dt);
                        // Slow enough that the other core takes questions up ahead; one whose
                        // answer is no longer wanted by the time it is done is dropped.
                        std::thread::sleep(std::time::Duration::from_micros(100));
                        (!abandoned()).then(|| stable(dt))
                    },
                    *start,
                    *relative,
                )
            });
            assert_eq!(
                found.map(f64::to_bits),
                expected.map(f64::to_bits),
                "from {start}"
            );
            // Every dt the oracle asked was asked, and at most one more a question.
            let called = called.into_inner().unwrap();
            assert!(asked.iter().all(|dt| called.contains(dt)), "from {start}");
            assert!(called.len() <= 2 * asked.len(), "from {start}");
        }
        // And the oracle itself finds the limit to the tolerance asked; from a start just above
        // it (the measured search starts at theory's limit), with two questions.
        for start in [1.0, 0.3 * (1.0 + 1e-7)] {
            let (found, asked) = one_at_a_time(below(0.3), start, 1e-6);
            let found = found.unwrap();
            assert!(found <= 0.3 && 0.3 - found <= 1e-6 * 0.3);
            assert!(start == 1.0 || asked.len() == 2, "{asked:?}");
        }
    }
}
