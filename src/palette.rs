//! How each method and each energy series looks wherever it is drawn: the app's panes, trails
//! and charts, and the report's SVG plots. The core names the methods; their colours live here.

use crate::core::Integrator;

/// A method's colour: a terminal colour for the app, and print colours for the SVG plot and the
/// app's dimmed trails.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Swatch {
    /// ANSI colour number (1 red, 2 green, 3 yellow …): the terminal's theme decides the shade.
    pub ansi: u8,
    /// Dark enough to read on white.
    pub print: [u8; 3],
    /// The same hue dimmed, for the older half of a trail.
    pub dim: [u8; 3],
    /// The method's symbol where colour cannot tell methods apart (ASCII plots, legends).
    pub symbol: char,
}

/// The colour of a method, the same in every pane, chart and plot.
pub fn swatch(integrator: Integrator) -> Swatch {
    match integrator {
        Integrator::Euler => Swatch {
            ansi: 1,
            print: [205, 30, 30],
            dim: [110, 30, 30],
            symbol: 'e',
        },
        Integrator::EulerCromer => Swatch {
            ansi: 3,
            print: [200, 150, 0],
            dim: [110, 100, 20],
            symbol: 'c',
        },
        Integrator::Verlet(_) => Swatch {
            ansi: 2,
            print: [20, 150, 50],
            dim: [25, 100, 40],
            symbol: 'v',
        },
        Integrator::RungeKutta4 => Swatch {
            ansi: 4,
            print: [30, 90, 200],
            dim: [40, 60, 120],
            symbol: 'r',
        },
        Integrator::Yoshida4 => Swatch {
            ansi: 5,
            print: [160, 40, 170],
            dim: [100, 40, 105],
            symbol: 'y',
        },
    }
}

/// The colour an energy series is drawn in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ink {
    /// The pane's method's own colour (its swatch's).
    Method,
    /// An ANSI colour number, as a swatch's.
    Ansi(u8),
    /// The terminal's own text colour.
    Foreground,
}

/// An energy series' colour and symbol (its ASCII marker and its tag in the legend).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mark {
    pub ink: Ink,
    pub symbol: char,
}

/// The total energy, and in the log view the error of total + dissipated that stands for it.
pub const TOTAL_ENERGY: Mark = Mark {
    ink: Ink::Method,
    symbol: '*',
};
pub const KINETIC_ENERGY: Mark = Mark {
    ink: Ink::Ansi(4),
    symbol: 'k',
};
pub const POTENTIAL_ENERGY: Mark = Mark {
    ink: Ink::Ansi(5),
    symbol: 'p',
};
/// Total + dissipated, which a damped run conserves.
pub const CONSERVED_ENERGY: Mark = Mark {
    ink: Ink::Foreground,
    symbol: '+',
};
/// E₀, the level the conserved energy should keep.
pub const INITIAL_ENERGY: Mark = Mark {
    ink: Ink::Foreground,
    symbol: '-',
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_method_and_every_energy_series_has_a_symbol_of_its_own() {
        let methods = Integrator::EVERY.map(|m| swatch(m).symbol);
        let series = [
            TOTAL_ENERGY,
            KINETIC_ENERGY,
            POTENTIAL_ENERGY,
            CONSERVED_ENERGY,
            INITIAL_ENERGY,
        ]
        .map(|mark| mark.symbol);
        let symbols: Vec<char> = methods.into_iter().chain(series).collect();
        for (i, a) in symbols.iter().enumerate() {
            assert!(!symbols[i + 1..].contains(a), "{a} twice");
        }
        let colours = Integrator::EVERY.map(|m| swatch(m).ansi);
        assert!((1..colours.len()).all(|i| !colours[i..].contains(&colours[i - 1])));
    }
}
