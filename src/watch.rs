//! Lesson files watched for saves: the app reads the lesson file it opened again, `ruch check
//! --watch` checks its files again. An editor saves by writing the file in place, or by writing
//! another file and renaming it over this one (or by removing it and creating it anew), which
//! ends a watch on the file itself: so each file's directory is watched, and its events are
//! matched by the file's name (a file that is a symbolic link is heard in its target's directory
//! too, under the target's name: an editor saves the target). The writes of one save (a truncation, then the text) come as a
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
    /// Per file, where its saves are heard: its directory (absolute, symbolic links resolved, as
    /// the events name it) and name, and for a symbolic link its target's too.
    files: Vec<Vec<(PathBuf, OsString)>>,
    /// Per file, whether it changed since its last save was given.
    changed: Vec<bool>,
    /// When the last event of a file came, while a save is pending.
    last: Option<Instant>,
}

impl Watch {
    /// Watches `files` (which need not exist yet; their directories must): the directory of each,
    /// and of a symbolic link's target, once, not recursively. The error says which directory
    /// could not be watched and why.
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
            let cannot = |directory: &Path, e: &dyn std::fmt::Display| {
                format!("{}: cannot watch for saves: {e}", directory.display())
            };
            let mut places = vec![(
                std::fs::canonicalize(directory).map_err(|e| cannot(directory, &e))?,
                name.to_owned(),
            )];
            // A symbolic link's target, as its link is at this moment (a file not there yet has
            // none; nor is a link made later followed).
            if let Ok(target) = std::fs::canonicalize(file)
                && let (Some(directory), Some(name)) = (target.parent(), target.file_name())
                && places[0] != (directory.to_path_buf(), name.to_owned())
            {
                places.push((directory.to_path_buf(), name.to_owned()));
            }
            for (directory, _) in &places {
                if !watched.contains(directory) {
                    watcher
                        .watch(directory, RecursiveMode::NonRecursive)
                        .map_err(|e| cannot(directory, &e))?;
                    watched.push(directory.clone());
                }
            }
            named.push(places);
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
                    self.files[i].iter().any(|(directory, name)| {
                        event.paths.iter().any(|path| {
                            path.parent() == Some(directory.as_path())
                                && path.file_name() == Some(name.as_os_str())
                        })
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

    /// A watch of `files` and of marks (files of `dir` of their own, the last watched), which
    /// tells apart the saves of one action from the next's.
    struct Marked {
        watch: Watch,
        /// How many files are watched before the marks.
        files: usize,
        marks: Vec<PathBuf>,
        /// How many marks were saved.
        looks: usize,
    }

    impl Marked {
        fn new(files: &[PathBuf], dir: &Path) -> Self {
            // One mark a look: a mark's own events may be seen after its look ended.
            let marks: Vec<PathBuf> = (0..8).map(|i| dir.join(format!("mark-{i}"))).collect();
            Self {
                watch: Watch::new(&[files, &marks].concat()).unwrap(),
                files: files.len(),
                marks,
                looks: 0,
            }
        }

        /// The files (of those given, not the marks) that `act` saved. A fresh mark is saved
        /// after `act`: the watch's events come in the order of the changes, so once the mark's
        /// save is seen, every save of `act` has been, and none is left over for the next look,
        /// however late the events come. The limit of 10 s only stops a test that would
        /// otherwise wait for ever.
        fn saves_of(&mut self, act: impl FnOnce()) -> Vec<usize> {
            act();
            std::fs::write(&self.marks[self.looks], "").unwrap();
            let mark = self.files + self.looks;
            self.looks += 1;
            let mut seen = std::collections::BTreeSet::new();
            let start = Instant::now();
            while !seen.contains(&mark) {
                assert!(
                    start.elapsed() < Duration::from_secs(10),
                    "the mark's save was never seen"
                );
                seen.extend(self.watch.saved(Duration::from_millis(100)));
            }
            seen.into_iter().filter(|&i| i < self.files).collect()
        }
    }

    #[test]
    fn a_write_in_place_and_a_rename_over_the_file_are_saves_of_it_alone() {
        let dir = directory("saves");
        let (file, other) = (dir.join("lesson.toml"), dir.join("other.toml"));
        std::fs::write(&file, "a").unwrap();
        std::fs::write(&other, "a").unwrap();
        let mut watch = Marked::new(&[file.clone(), other.clone()], &dir);
        let write = || std::fs::write(&file, "b").unwrap();
        assert_eq!(watch.saves_of(write), [0]);
        let rename = || {
            let swap = dir.join(".lesson.toml.swp");
            std::fs::write(&swap, "c").unwrap();
            std::fs::rename(&swap, &other).unwrap();
        };
        assert_eq!(watch.saves_of(rename), [1]);
        // Reading the file is no save.
        let read = || drop(std::fs::read(&file).unwrap());
        assert_eq!(watch.saves_of(read), Vec::<usize>::new());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// An editor writes a symbolic link's target, in place or by a rename over it, in the
    /// target's folder.
    #[test]
    fn a_save_of_a_symbolic_links_target_in_another_folder_is_a_save_of_the_link() {
        let dir = directory("link");
        let real = dir.join("real");
        std::fs::create_dir_all(&real).unwrap();
        let (target, link) = (real.join("target.toml"), dir.join("lesson.toml"));
        std::fs::write(&target, "a").unwrap();
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let mut watch = Marked::new(std::slice::from_ref(&link), &dir);
        let write = || std::fs::write(&target, "b").unwrap();
        assert_eq!(watch.saves_of(write), [0]);
        let rename = || {
            let swap = real.join(".target.toml.swp");
            std::fs::write(&swap, "c").unwrap();
            std::fs::rename(&swap, &target).unwrap();
        };
        assert_eq!(watch.saves_of(rename), [0]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
