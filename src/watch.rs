//! Lesson files watched for saves: the app reads the lesson file it opened again, `ruch check
//! --watch` checks its files again. An editor saves by writing the file in place, or by writing
//! another file and renaming it over this one (or by removing it and creating it anew), which
//! ends a watch on the file itself: so each file's directory is watched, and its events are
//! matched by the file's name. The writes of one save (a truncation, then the text) come as a
//! burst, taken as one save once the file has been quiet for [`QUIET`], so that a half-written
//! file is not read.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use notify::event::{AccessKind, AccessMode};
use notify::{Config, Event, EventKind, EventKindMask, RecommendedWatcher, RecursiveMode, Watcher};

/// How long a file's events must stop before its save is taken: longer than the gaps between
/// an editor's writes of one save, short against a person's reaction.
pub const QUIET: Duration = Duration::from_millis(50);

/// Some files, watched for saves from [`Watch::new`] on.
pub struct Watch {
    /// Kept for its events: dropping it ends the watch.
    _watcher: RecommendedWatcher,
    events: Receiver<notify::Result<Event>>,
    /// Each file's directory (absolute, symbolic links resolved, as the events name it) and name.
    files: Vec<(PathBuf, OsString)>,
    /// Per file, whether it changed since its last save was given.
    changed: Vec<bool>,
    /// When the last event of a file came, while a save is pending.
    last: Option<Instant>,
}

impl Watch {
    /// Watches `files` (which need not exist yet; their directories must): the directory of each,
    /// once, not recursively. The error says which directory could not be watched and why.
    pub fn new(files: &[PathBuf]) -> Result<Self, String> {
        let (sender, events) = mpsc::channel();
        // Creation, removal, renames, writes and the close after a write: not an open or a read
        // (a reload opens and reads the file), nor a change of its modes or times.
        let kinds = EventKindMask::CORE.difference(EventKindMask::MODIFY_META)
            | EventKindMask::ACCESS_CLOSE;
        let mut watcher =
            RecommendedWatcher::new(sender, Config::default().with_event_kinds(kinds))
                .map_err(|e| format!("cannot watch for saves: {e}"))?;
        let mut named = Vec::with_capacity(files.len());
        let mut watched: Vec<PathBuf> = Vec::new();
        for file in files {
            let name = file
                .file_name()
                .ok_or_else(|| format!("{}: not a file name to watch", file.display()))?;
            let directory = match file.parent() {
                Some(parent) if !parent.as_os_str().is_empty() => parent,
                _ => Path::new("."),
            };
            let cannot = |e: &dyn std::fmt::Display| {
                format!("{}: cannot watch for saves: {e}", directory.display())
            };
            let directory = std::fs::canonicalize(directory).map_err(|e| cannot(&e))?;
            if !watched.contains(&directory) {
                watcher
                    .watch(&directory, RecursiveMode::NonRecursive)
                    .map_err(|e| cannot(&e))?;
                watched.push(directory.clone());
            }
            named.push((directory, name.to_owned()));
        }
        Ok(Self {
            _watcher: watcher,
            events,
            changed: vec![false; named.len()],
            files: named,
            last: None,
        })
    }

    /// Waits up to `timeout` (zero: only looks) for saves: the indices, in the order given to
    /// [`Watch::new`], of the files saved, or none when the time ran out first.
    pub fn saved(&mut self, timeout: Duration) -> Vec<usize> {
        let deadline = Instant::now() + timeout;
        loop {
            while let Ok(event) = self.events.try_recv() {
                self.take(event, Instant::now());
            }
            let now = Instant::now();
            if let Some(last) = self.last
                && now >= last + QUIET
            {
                self.last = None;
                return (0..self.changed.len())
                    .filter(|&i| std::mem::take(&mut self.changed[i]))
                    .collect();
            }
            let until = self
                .last
                .map_or(deadline, |last| deadline.min(last + QUIET));
            if now >= until {
                return Vec::new();
            }
            match self.events.recv_timeout(until - now) {
                Ok(event) => self.take(event, Instant::now()),
                Err(RecvTimeoutError::Timeout) => {}
                // The watcher, which this holds, sends until it is dropped: not reached.
                Err(RecvTimeoutError::Disconnected) => {
                    std::thread::sleep(until - now);
                }
            }
        }
    }

    /// Notes the files an event touches. An error of the watch, or a lost event (the kernel's
    /// queue overflowed), may hide a save of any file: every one is read again.
    fn take(&mut self, event: notify::Result<Event>, at: Instant) {
        let touched: Vec<usize> = match &event {
            Ok(event) if event.need_rescan() => (0..self.files.len()).collect(),
            Ok(event) if !counts(&event.kind) => Vec::new(),
            Ok(event) => (0..self.files.len())
                .filter(|&i| {
                    let (directory, name) = &self.files[i];
                    event.paths.iter().any(|path| {
                        path.parent() == Some(directory.as_path())
                            && path.file_name() == Some(name.as_os_str())
                    })
                })
                .collect(),
            Err(_) => (0..self.files.len()).collect(),
        };
        for &i in &touched {
            self.changed[i] = true;
        }
        if !touched.is_empty() {
            self.last = Some(at);
        }
    }
}

/// Whether an event of this kind may change a file's text: any but an access other than the close
/// after a write (some backends report every kind, whatever the mask asks).
fn counts(kind: &EventKind) -> bool {
    match kind {
        EventKind::Access(AccessKind::Close(AccessMode::Write)) => true,
        EventKind::Access(_) => false,
        EventKind::Modify(notify::event::ModifyKind::Metadata(_)) => false,
        _ => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh directory under the system's temporary one, for one test.
    fn directory(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("ruch-watch-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// The saves seen within 10 s (a save is seen in milliseconds; the limit only stops a test
    /// that would otherwise wait for ever).
    fn saves(watch: &mut Watch) -> Vec<usize> {
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(10) {
            let saved = watch.saved(Duration::from_millis(100));
            if !saved.is_empty() {
                return saved;
            }
        }
        Vec::new()
    }

    #[test]
    fn a_write_in_place_and_a_rename_over_the_file_are_saves_of_it_alone() {
        let dir = directory("saves");
        let (file, other) = (dir.join("lesson.toml"), dir.join("other.toml"));
        std::fs::write(&file, "a").unwrap();
        std::fs::write(&other, "a").unwrap();
        let mut watch = Watch::new(&[file.clone(), other.clone()]).unwrap();
        std::fs::write(&file, "b").unwrap();
        assert_eq!(saves(&mut watch), [0]);
        let swap = dir.join(".lesson.toml.swp");
        std::fs::write(&swap, "c").unwrap();
        std::fs::rename(&swap, &other).unwrap();
        assert_eq!(saves(&mut watch), [1]);
        // Reading the file is no save.
        std::fs::read(&file).unwrap();
        assert_eq!(watch.saved(QUIET * 4), Vec::<usize>::new());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
