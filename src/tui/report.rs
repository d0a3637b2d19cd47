//! The report of the current lesson, measured on a background thread while the app runs on.

use std::sync::mpsc::{Receiver, TryRecvError, channel};

use crate::lesson::Lesson;
use crate::report::{self, LessonReport, Progress};

enum Message {
    Progress(Progress),
    Done(Box<LessonReport>),
}

/// A report being measured, or measured.
pub struct ReportJob {
    /// Index of the lesson in the app's list.
    pub lesson: usize,
    pub progress: Progress,
    pub result: Option<LessonReport>,
    /// Per integrator, log₁₀ of (position error, seconds) of the rows that did not diverge.
    pub series: Vec<(&'static str, Vec<(f64, f64)>)>,
    messages: Receiver<Message>,
}

impl ReportJob {
    pub fn start(lesson: &Lesson, index: usize) -> Self {
        let (sender, messages) = channel();
        let lesson = lesson.clone();
        std::thread::spawn(move || {
            let report = report::sweep(&lesson, None, report::Timing::default(), &mut |p| {
                let _ = sender.send(Message::Progress(p));
            });
            // The app may have gone (or moved on); nobody is left to tell.
            let _ = sender.send(Message::Done(Box::new(report)));
        });
        Self {
            lesson: index,
            progress: Progress { done: 0, total: 0 },
            result: None,
            series: Vec::new(),
            messages,
        }
    }

    pub fn is_running(&self) -> bool {
        self.result.is_none()
    }

    /// Takes in what the thread has sent so far.
    pub fn poll(&mut self) {
        loop {
            match self.messages.try_recv() {
                Ok(Message::Progress(p)) => self.progress = p,
                Ok(Message::Done(report)) => {
                    self.series = series(&report);
                    self.result = Some(*report);
                }
                Err(TryRecvError::Empty | TryRecvError::Disconnected) => return,
            }
        }
    }
}

fn series(report: &LessonReport) -> Vec<(&'static str, Vec<(f64, f64)>)> {
    let mut names: Vec<&'static str> = report.rows.iter().map(|r| r.integrator).collect();
    names.dedup();
    names
        .into_iter()
        .map(|name| {
            let points = report
                .rows
                .iter()
                .filter(|r| r.integrator == name && !r.diverged)
                .filter_map(|r| {
                    Some((
                        r.position_error.filter(|e| *e > report::ROUNDOFF)?.log10(),
                        r.seconds.log10(),
                    ))
                })
                .collect();
            (name, points)
        })
        .collect()
}
