//! The report of the current lesson, measured on a background thread while the app runs on.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, channel};

use crate::core::Integrator;
use crate::lesson::{Lesson, SceneOverride};
use crate::report::{self, LessonReport, Progress, SweepError};

enum Message {
    Progress(Progress),
    Done(Result<Box<LessonReport>, SweepError>),
}

/// A report being measured, or measured. Dropping it stops the measuring thread.
pub struct ReportJob {
    /// Index of the lesson in the app's list.
    pub lesson: usize,
    /// The methods measured.
    pub methods: Vec<Integrator>,
    /// How each row is timed.
    pub timing: report::Timing,
    pub progress: Progress,
    pub result: Option<Result<LessonReport, SweepError>>,
    /// Per integrator, log₁₀ of (position error, seconds) of the rows that did not diverge.
    pub series: Vec<(Integrator, Vec<(f64, f64)>)>,
    messages: Receiver<Message>,
    cancelled: Arc<AtomicBool>,
}

impl ReportJob {
    /// Starts measuring the lesson's scene with `changes` under `methods` (those whose panes are
    /// shown); `index` is the lesson's place in the app.
    pub fn start(
        lesson: &Lesson,
        changes: SceneOverride,
        index: usize,
        methods: Vec<Integrator>,
    ) -> Self {
        let (sender, messages) = channel();
        let cancelled = Arc::new(AtomicBool::new(false));
        let (total, timing) = (report::planned_runs(&methods), report::Timing::default());
        let (lesson, stop, measured) = (lesson.clone(), Arc::clone(&cancelled), methods.clone());
        std::thread::spawn(move || {
            let report = report::sweep(&lesson, changes, &measured, None, timing, &mut |p| {
                let _ = sender.send(Message::Progress(p));
                !stop.load(Ordering::Relaxed)
            });
            // The app may have gone (or moved on); nobody is left to tell.
            let _ = sender.send(Message::Done(report.map(Box::new)));
        });
        Self {
            lesson: index,
            methods,
            timing,
            progress: Progress { done: 0, total },
            result: None,
            series: Vec::new(),
            messages,
            cancelled,
        }
    }

    pub fn is_running(&self) -> bool {
        self.result.is_none()
    }

    /// Takes in what the thread has sent so far.
    pub fn poll(&mut self) {
        while let Ok(message) = self.messages.try_recv() {
            match message {
                Message::Progress(p) => self.progress = p,
                Message::Done(report) => {
                    if let Ok(report) = &report {
                        self.series = series(report);
                    }
                    self.result = Some(report.map(|r| *r));
                }
            }
        }
    }
}

impl Drop for ReportJob {
    fn drop(&mut self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }
}

fn series(report: &LessonReport) -> Vec<(Integrator, Vec<(f64, f64)>)> {
    report
        .orders
        .iter()
        .map(|order| {
            let points = report
                .rows
                .iter()
                .filter(|r| r.integrator == order.integrator)
                .filter_map(|r| Some((report.charted(r)?.log10(), r.seconds.log10())))
                .collect();
            (order.integrator, points)
        })
        .collect()
}
