//! The panes: which lanes show one, which is drawn large, and how they draw.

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

/// Which panes show, which is large, and what they draw and how.
pub struct Panes {
    /// Per lane, whether its pane is shown.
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
    /// The panes `shown` per lane, none large, with trails and the exact solution.
    pub fn new(shown: Vec<bool>, markers: Markers) -> Self {
        Self {
            shown,
            focus: None,
            markers,
            trails: true,
            exact: true,
            log_energy: false,
        }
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
