//! How each method and each energy series looks wherever it is drawn: the app's panes, trails
//! and charts, and the report's SVG plots. The core names the methods; their colours live here.

use crate::core::Integrator;

/// The terminal's background the screen's colours are chosen for: they are RGB, so that each
/// reads (a contrast of at least 3:1, tested) whatever the terminal's own palette.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Theme {
    #[default]
    Dark,
    Light,
}

impl std::str::FromStr for Theme {
    type Err = String;

    fn from_str(name: &str) -> Result<Self, String> {
        match name {
            "dark" => Ok(Self::Dark),
            "light" => Ok(Self::Light),
            _ => Err(format!("{name:?} is not a theme: dark or light")),
        }
    }
}

impl Theme {
    /// Backgrounds of common terminal themes of this kind (black, a grey, Solarized), for the
    /// contrast test; the first is the one a trail fades towards.
    pub fn backgrounds(self) -> &'static [[u8; 3]] {
        match self {
            Theme::Dark => &[[0, 0, 0], [30, 30, 30], [0, 43, 54]],
            Theme::Light => &[[255, 255, 255], [253, 246, 227], [238, 238, 238]],
        }
    }
}

/// What a colour says on the screen, beside the methods' own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Hints, axis labels, borders and springs: there, but quiet.
    Muted,
    /// Messages, the help's keys, the damping badge.
    Accent,
    Paused,
    Running,
    /// An overflow.
    Alarm,
    Kinetic,
    Potential,
}

impl Role {
    pub const EVERY: [Role; 7] = [
        Role::Muted,
        Role::Accent,
        Role::Paused,
        Role::Running,
        Role::Alarm,
        Role::Kinetic,
        Role::Potential,
    ];
}

/// The colour of `role` on `theme`'s background.
pub fn role(theme: Theme, role: Role) -> [u8; 3] {
    let (dark, light) = match role {
        Role::Muted => ([150, 150, 150], [96, 96, 96]),
        Role::Accent => ([80, 200, 220], [0, 110, 130]),
        Role::Paused => ([230, 190, 60], [150, 95, 0]),
        Role::Running => ([80, 200, 100], [20, 125, 45]),
        Role::Alarm => ([245, 90, 90], [190, 20, 20]),
        Role::Kinetic => ([110, 150, 255], [30, 80, 200]),
        Role::Potential => ([220, 120, 230], [150, 40, 160]),
    };
    match theme {
        Theme::Dark => dark,
        Theme::Light => light,
    }
}

/// A method's colour: the screen's on each theme, and a print colour for the SVG plot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Swatch {
    /// On a dark background and on a light one.
    pub dark: [u8; 3],
    pub light: [u8; 3],
    /// Dark enough to read on white.
    pub print: [u8; 3],
    /// The method's symbol where colour cannot tell methods apart (ASCII plots, legends).
    pub symbol: char,
}

impl Swatch {
    /// The method's colour on `theme`.
    pub fn on(&self, theme: Theme) -> [u8; 3] {
        match theme {
            Theme::Dark => self.dark,
            Theme::Light => self.light,
        }
    }

    /// The same hue half-way to the background, for the older half of a trail: fainter on
    /// either theme.
    pub fn faded(&self, theme: Theme) -> [u8; 3] {
        let background = theme.backgrounds()[0];
        let colour = self.on(theme);
        std::array::from_fn(|k| ((u16::from(colour[k]) + u16::from(background[k])) / 2) as u8)
    }
}

/// The colour of a method, the same in every pane, chart and plot.
pub fn swatch(integrator: Integrator) -> Swatch {
    match integrator {
        Integrator::Euler => Swatch {
            dark: [240, 80, 80],
            light: [200, 30, 30],
            print: [205, 30, 30],
            symbol: 'e',
        },
        Integrator::EulerCromer => Swatch {
            dark: [225, 185, 40],
            light: [140, 100, 0],
            print: [200, 150, 0],
            symbol: 'c',
        },
        Integrator::Verlet(_) => Swatch {
            dark: [70, 200, 90],
            light: [20, 130, 50],
            print: [20, 150, 50],
            symbol: 'v',
        },
        Integrator::RungeKutta4 => Swatch {
            dark: [100, 150, 250],
            light: [30, 90, 200],
            print: [30, 90, 200],
            symbol: 'r',
        },
        Integrator::Yoshida4 => Swatch {
            dark: [210, 110, 220],
            light: [160, 40, 170],
            print: [160, 40, 170],
            symbol: 'y',
        },
        Integrator::ImplicitEuler => Swatch {
            dark: [240, 140, 60],
            light: [170, 75, 0],
            print: [190, 85, 0],
            symbol: 'i',
        },
        Integrator::ImplicitMidpoint => Swatch {
            dark: [70, 200, 200],
            light: [0, 115, 120],
            print: [0, 125, 130],
            symbol: 'm',
        },
        Integrator::Xpbd { .. } => Swatch {
            dark: [190, 190, 240],
            light: [80, 70, 170],
            print: [80, 70, 170],
            symbol: 'x',
        },
    }
}

/// The contrast ratio of two colours (WCAG 2: relative luminances, (L₁ + 0.05) / (L₂ + 0.05)),
/// from 1 to 21.
pub fn contrast(a: [u8; 3], b: [u8; 3]) -> f64 {
    let luminance = |c: [u8; 3]| {
        let linear = |v: u8| {
            let v = f64::from(v) / 255.0;
            if v <= 0.04045 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        };
        0.2126 * linear(c[0]) + 0.7152 * linear(c[1]) + 0.0722 * linear(c[2])
    };
    let (la, lb) = (luminance(a), luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

/// The colour an energy series is drawn in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ink {
    /// The pane's method's own colour (its swatch's).
    Method,
    Role(Role),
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
    ink: Ink::Role(Role::Kinetic),
    symbol: 'k',
};
pub const POTENTIAL_ENERGY: Mark = Mark {
    ink: Ink::Role(Role::Potential),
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
        let colours = Integrator::EVERY.map(|m| swatch(m).dark);
        assert!((1..colours.len()).all(|i| !colours[i..].contains(&colours[i - 1])));
    }

    /// Every colour the screen draws text or lines in reads on every background of its theme
    /// (WCAG contrast ≥ 3:1, the bar for large text and graphics); a trail's older half is
    /// fainter than its method's colour, yet still there.
    #[test]
    fn every_colour_reads_on_its_themes_backgrounds() {
        for theme in [Theme::Dark, Theme::Light] {
            let colours = Integrator::EVERY
                .map(|m| (format!("{m:?}"), swatch(m).on(theme)))
                .into_iter()
                .chain(Role::EVERY.map(|r| (format!("{r:?}"), role(theme, r))));
            for (name, colour) in colours {
                for &background in theme.backgrounds() {
                    let ratio = contrast(colour, background);
                    assert!(
                        ratio >= 3.0,
                        "{theme:?}: {name} on {background:?} is {ratio:.2}:1"
                    );
                }
            }
            for m in Integrator::EVERY {
                let background = theme.backgrounds()[0];
                let (full, faded) = (swatch(m).on(theme), swatch(m).faded(theme));
                let ratio = contrast(faded, background);
                assert!(
                    ratio < contrast(full, background),
                    "{theme:?}: {m:?}'s trail"
                );
                assert!(ratio >= 1.5, "{theme:?}: {m:?}'s trail is {ratio:.2}:1");
            }
        }
        assert!((contrast([0, 0, 0], [255, 255, 255]) - 21.0).abs() < 1e-9);
    }
}
