//! The panes: the set of methods that runs, which of its lanes show a pane, which is drawn
//! large, and how they draw.

use crate::core::Integrator;

/// The methods that run together, a lane each: more than the number keys could name at once
/// would be too many panes to read, so the keys 1, 2, … toggle the panes of one set, and `s`
/// switches the set (restarting the run, since a lane starts at t = 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodSet {
    /// The five explicit methods: the three, then the two fourth-order references.
    Explicit,
    /// Backward Euler, the implicit midpoint rule and XPBD.
    Stiff,
    /// All eight, explicit then stiff.
    Every,
}

impl MethodSet {
    /// The order `s` goes through them.
    const CYCLE: [Self; 3] = [Self::Explicit, Self::Stiff, Self::Every];

    /// The set's methods, in pane order.
    pub fn methods(self) -> &'static [Integrator] {
        match self {
            Self::Explicit => &Integrator::EXPLICIT,
            Self::Stiff => &Integrator::STIFF,
            Self::Every => &Integrator::EVERY,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Explicit => "explicit",
            Self::Stiff => "stiff",
            Self::Every => "every",
        }
    }

    /// How many of the set's panes show, for the header: "3 of 5 explicit", "4 of all 8".
    pub fn shown(self, shown: usize) -> String {
        let n = self.methods().len();
        match self {
            Self::Every => format!("{shown} of all {n}"),
            _ => format!("{shown} of {n} {}", self.name()),
        }
    }

    /// The first set of [`CYCLE`](Self::CYCLE) that holds every method of `panes`.
    pub fn holding(panes: &[Integrator]) -> Self {
        Self::CYCLE
            .into_iter()
            .find(|set| panes.iter().all(|m| set.methods().contains(m)))
            .unwrap_or(Self::Every)
    }

    fn next(self) -> Self {
        let at = Self::CYCLE.iter().position(|&s| s == self).unwrap_or(0);
        Self::CYCLE[(at + 1) % Self::CYCLE.len()]
    }

    /// The panes a set shows when `s` switches to it: the three of the explicit set, every
    /// stiff method, and with every method Verlet beside the stiff ones (the explicit method
    /// they are measured against).
    fn opening(self) -> &'static [Integrator] {
        match self {
            Self::Explicit => &Integrator::THREE,
            Self::Stiff => &Integrator::STIFF,
            Self::Every => &[
                Integrator::VERLET,
                Integrator::ImplicitEuler,
                Integrator::ImplicitMidpoint,
                Integrator::XPBD,
            ],
        }
    }
}

/// How the canvases draw points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Markers {
    Braille,
    HalfBlock,
    Ascii,
}

impl Markers {
    fn next(self) -> Self {
        match self {
            Self::Braille => Self::HalfBlock,
            Self::HalfBlock => Self::Ascii,
            Self::Ascii => Self::Braille,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Braille => "Braille",
            Self::HalfBlock => "half-block",
            Self::Ascii => "ASCII",
        }
    }
}

/// Which methods run, which panes show, which is large, and what they draw and how.
pub struct Panes {
    set: MethodSet,
    /// Per lane (per method of the set), whether its pane is shown.
    shown: Vec<bool>,
    /// The lane whose pane is drawn large, if one is.
    focus: Option<usize>,
    markers: Markers,
    trails: bool,
    exact: bool,
    /// Whether the energy plots show log₁₀ of the energy error instead of the energies.
    log_energy: bool,
}

impl Panes {
    /// The panes of the methods `shown` (none: the three), in the first set that holds them,
    /// none large, with trails and the exact solution.
    pub fn new(shown: &[Integrator], markers: Markers) -> Self {
        let mut panes = Self {
            set: MethodSet::Explicit,
            shown: Vec::new(),
            focus: None,
            markers,
            trails: true,
            exact: true,
            log_energy: false,
        };
        panes.show(shown);
        panes
    }

    /// The panes of the methods `shown` (none: the three), in the first set that holds them;
    /// whether the set changed (the run then has other lanes).
    pub fn show(&mut self, shown: &[Integrator]) -> bool {
        let shown = if shown.is_empty() {
            &Integrator::THREE[..]
        } else {
            shown
        };
        let set = MethodSet::holding(shown);
        let changed = set != self.set;
        self.set = set;
        self.shown = set.methods().iter().map(|m| shown.contains(m)).collect();
        self.focus = None;
        changed
    }

    /// The next set, with the panes it opens with.
    pub fn next_set(&mut self) -> MethodSet {
        let set = self.set.next();
        self.set = set;
        self.shown = set
            .methods()
            .iter()
            .map(|m| set.opening().contains(m))
            .collect();
        self.focus = None;
        set
    }

    /// The set of methods that runs.
    pub fn set(&self) -> MethodSet {
        self.set
    }

    /// Per lane, whether its pane is shown.
    pub fn shown(&self) -> &[bool] {
        &self.shown
    }

    /// The lanes whose panes are shown.
    pub fn lanes(&self) -> Vec<usize> {
        (0..self.shown.len()).filter(|&l| self.shown[l]).collect()
    }

    /// The lane whose pane is drawn large, if one is.
    pub fn focus(&self) -> Option<usize> {
        self.focus
    }

    pub fn markers(&self) -> Markers {
        self.markers
    }

    pub fn trails(&self) -> bool {
        self.trails
    }

    pub fn exact(&self) -> bool {
        self.exact
    }

    pub fn log_energy(&self) -> bool {
        self.log_energy
    }

    /// Shows or hides a lane's pane, unless it is the last shown; whether it did.
    pub fn toggle(&mut self, lane: usize) -> bool {
        let mut shown = self.shown.clone();
        shown[lane] = !shown[lane];
        let any = shown.contains(&true);
        if any {
            self.shown = shown;
        }
        any
    }

    /// The next shown pane large, and after the last, none; false (and none) with one pane.
    pub fn cycle_focus(&mut self) -> bool {
        let lanes = self.lanes();
        if lanes.len() < 2 {
            self.focus = None;
            return false;
        }
        self.focus = match self.focus.and_then(|f| lanes.iter().position(|&l| l == f)) {
            None => lanes.first().copied(),
            Some(i) => lanes.get(i + 1).copied(),
        };
        true
    }

    pub fn cycle_markers(&mut self) -> Markers {
        self.markers = self.markers.next();
        self.markers
    }

    pub fn toggle_trails(&mut self) {
        self.trails = !self.trails;
    }

    pub fn toggle_exact(&mut self) {
        self.exact = !self.exact;
    }

    /// Energies or log₁₀ of the energy error, whichever they were not; whether now the log.
    pub fn toggle_log_energy(&mut self) -> bool {
        self.log_energy = !self.log_energy;
        self.log_energy
    }
}
