//! How the scene maps onto a canvas and back: the view a lesson asks for, the 3-D rotation, and
//! the extent every pane shares. Pure geometry: nothing here knows the app.

use ratatui::layout::Rect;

use crate::extent::Extent;
use crate::lesson::View;

/// A mouse press grabs a body drawn within this many cells (counted as columns; a row is two).
const GRAB_CELLS: f64 = 6.0;

/// What a canvas shows of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    view: View,
    dimensions: usize,
    /// Yaw and pitch of the 3-D view, radians.
    rotation: (f64, f64),
    /// The lesson's extent.
    extent: Extent,
    /// The extent fitted to the bodies (`z`), shown instead of the lesson's while there is one.
    fit: Option<Extent>,
}

/// The x and y ranges a canvas spans.
pub type Bounds = ([f64; 2], [f64; 2]);

impl Camera {
    /// The starting view of a lesson.
    pub fn new(view: View, dimensions: usize, extent: Extent) -> Self {
        Self {
            view,
            dimensions,
            rotation: (0.5, 0.35),
            extent,
            fit: None,
        }
    }

    /// Another lesson's view over its extent, turned as this one is.
    pub fn enter(&mut self, view: View, dimensions: usize, extent: Extent) {
        *self = Self {
            rotation: self.rotation,
            ..Self::new(view, dimensions, extent)
        };
    }

    pub fn view(&self) -> View {
        self.view
    }

    /// Yaw and pitch of the 3-D view, radians.
    pub fn rotation(&self) -> (f64, f64) {
        self.rotation
    }

    /// The lesson's extent.
    pub fn lesson_extent(&self) -> &Extent {
        &self.extent
    }

    /// The extent shown: the fit, if there is one, else the lesson's.
    pub fn extent(&self) -> &Extent {
        self.fit.as_ref().unwrap_or(&self.extent)
    }

    /// Whether the view is fitted to the bodies instead of the lesson's extent.
    pub fn is_fitted(&self) -> bool {
        self.fit.is_some()
    }

    /// Shows `fit` instead of the lesson's extent, or (`None`) the lesson's again.
    pub fn fit(&mut self, fit: Option<Extent>) {
        self.fit = fit;
    }

    /// Whether the canvas plots positions against each other (so springs can be drawn).
    pub fn is_spatial(&self) -> bool {
        self.view == View::Xy
    }

    /// Whether the canvas shows a 3-D scene turned by the rotation.
    pub fn is_rotated(&self) -> bool {
        self.view == View::Xy && self.dimensions == 3
    }

    /// Turns a 3-D view by (yaw, pitch); pitch stops short of the poles. Other views stay.
    pub fn turn(&mut self, yaw: f64, pitch: f64) {
        if self.dimensions == 3 {
            self.rotation.0 += yaw;
            self.rotation.1 = (self.rotation.1 + pitch).clamp(-1.5, 1.5);
        }
    }

    /// Where a state appears on the canvas, in the view's coordinates.
    pub fn project(&self, r: [f64; 3], v: [f64; 3], t: f64) -> (f64, f64) {
        match self.view {
            View::Xy if self.is_rotated() => {
                let c = self.extent().center();
                let s = rotate([r[0] - c[0], r[1] - c[1], r[2] - c[2]], self.rotation);
                (s[0], s[1])
            }
            View::Xy => (r[0], r[1]),
            View::Phase => (r[0], v[0]),
            View::Xt => (t, r[0]),
        }
    }

    /// The scene position under a canvas point, keeping what the view does not show from `body`.
    pub fn unproject(&self, (x, y): (f64, f64), body: [f64; 3]) -> [f64; 3] {
        match self.view {
            View::Xy if self.is_rotated() => {
                let c = self.extent().center();
                let depth = rotate(
                    [body[0] - c[0], body[1] - c[1], body[2] - c[2]],
                    self.rotation,
                )[2];
                let d = rotate_back([x, y, depth], self.rotation);
                [c[0] + d[0], c[1] + d[1], c[2] + d[2]]
            }
            View::Xy => [x, y, body[2]],
            View::Phase => [x, body[1], body[2]],
            View::Xt => [y, body[1], body[2]],
        }
    }

    /// The ranges of a canvas of `area` cells at time `t` (the x-t view scrolls with time).
    pub fn bounds(&self, area: Rect, t: f64) -> Bounds {
        let b = self.extent();
        match self.view {
            View::Xy if self.is_rotated() => {
                // The box of the extent as turned: its eight corners seen from this angle, so
                // that the scene fills the canvas at every angle.
                let c = b.center();
                let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
                for corner in 0..8 {
                    let pick = |k: usize| {
                        if corner >> k & 1 == 0 {
                            b.min[k]
                        } else {
                            b.max[k]
                        }
                    };
                    let s = rotate(
                        [pick(0) - c[0], pick(1) - c[1], pick(2) - c[2]],
                        self.rotation,
                    );
                    for k in 0..2 {
                        lo[k] = lo[k].min(s[k]);
                        hi[k] = hi[k].max(s[k]);
                    }
                }
                equal_aspect(
                    padded((lo[0], hi[0]), 0.08),
                    padded((lo[1], hi[1]), 0.08),
                    area,
                )
            }
            View::Xy => equal_aspect(
                padded((b.min[0], b.max[0]), 0.08),
                padded((b.min[1], b.max[1]), 0.08),
                area,
            ),
            View::Phase => (padded((b.min[0], b.max[0]), 0.08), padded(b.velocity, 0.08)),
            View::Xt => {
                let start = (t - b.window).max(0.0);
                (
                    [start, start + b.window],
                    padded((b.min[0], b.max[0]), 0.08),
                )
            }
        }
    }

    /// The movable body drawn nearest to a cell of `canvas`, among `bodies` (index, position,
    /// velocity), if one is near enough to grab.
    pub fn nearest(
        &self,
        canvas: Rect,
        t: f64,
        (column, row): (u16, u16),
        bodies: impl Iterator<Item = (usize, [f64; 3], [f64; 3])>,
    ) -> Option<usize> {
        let bounds = self.bounds(canvas, t);
        bodies
            .map(|(b, r, v)| {
                let (cx, cy) = cell_of(bounds, canvas, self.project(r, v, t));
                let (dx, dy) = (cx - (column as f64 + 0.5), 2.0 * (cy - (row as f64 + 0.5)));
                (b, dx * dx + dy * dy)
            })
            .filter(|(_, d)| d.is_finite() && *d <= GRAB_CELLS * GRAB_CELLS)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(b, _)| b)
    }
}

/// The canvas point at the centre of a cell of `canvas`.
pub fn point_at((x, y): Bounds, canvas: Rect, (column, row): (u16, u16)) -> (f64, f64) {
    let fx = (column.saturating_sub(canvas.x)) as f64 + 0.5;
    let fy = (row.saturating_sub(canvas.y)) as f64 + 0.5;
    (
        x[0] + fx / canvas.width as f64 * (x[1] - x[0]),
        y[1] - fy / canvas.height as f64 * (y[1] - y[0]),
    )
}

/// Where a canvas point falls on the screen, in fractional cells.
pub fn cell_of((x, y): Bounds, canvas: Rect, (px, py): (f64, f64)) -> (f64, f64) {
    (
        (px - x[0]) / (x[1] - x[0]) * canvas.width as f64 + canvas.x as f64,
        (y[1] - py) / (y[1] - y[0]) * canvas.height as f64 + canvas.y as f64,
    )
}

/// A range widened by `pad` of its length on each side, and never empty.
pub fn padded((lo, hi): (f64, f64), pad: f64) -> [f64; 2] {
    let span = hi - lo;
    if span > 1e-12 * (lo.abs() + hi.abs()) && span > 0.0 {
        [lo - pad * span, hi + pad * span]
    } else {
        let half = 0.5 * lo.abs().max(1.0);
        [lo - half, hi + half]
    }
}

/// Widens one range so that a unit in x and a unit in y look the same length on a canvas of
/// `area` cells (a cell is about twice as tall as wide).
fn equal_aspect(x: [f64; 2], y: [f64; 2], area: Rect) -> Bounds {
    let (w, h) = (area.width.max(1) as f64, 2.0 * area.height.max(1) as f64);
    let (sx, sy) = ((x[1] - x[0]) / w, (y[1] - y[0]) / h);
    let widen = |r: [f64; 2], factor: f64| {
        let (c, half) = ((r[0] + r[1]) / 2.0, (r[1] - r[0]) / 2.0 * factor);
        [c - half, c + half]
    };
    if sx > sy {
        (x, widen(y, sx / sy))
    } else {
        (widen(x, sy / sx), y)
    }
}

/// Rotates a 3-D offset by yaw (about the vertical axis) and then pitch; returns screen x,
/// screen y and depth.
fn rotate(d: [f64; 3], (yaw, pitch): (f64, f64)) -> [f64; 3] {
    let (sy, cy) = yaw.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (x1, z1) = (d[0] * cy + d[2] * sy, -d[0] * sy + d[2] * cy);
    [x1, d[1] * cp - z1 * sp, d[1] * sp + z1 * cp]
}

fn rotate_back(s: [f64; 3], (yaw, pitch): (f64, f64)) -> [f64; 3] {
    let (sy, cy) = yaw.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (y, z1) = (s[1] * cp + s[2] * sp, -s[1] * sp + s[2] * cp);
    [s[0] * cy - z1 * sy, y, s[0] * sy + z1 * cy]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(view: View, dimensions: usize) -> Camera {
        let extent = Extent {
            min: [-1.0, -2.0, 0.0],
            max: [3.0, 1.0, 2.0],
            velocity: (-1.0, 1.0),
            window: 5.0,
        };
        Camera::new(view, dimensions, extent)
    }

    #[test]
    fn unproject_undoes_project_in_every_view() {
        let (r, v) = ([0.7, -0.4, 1.3], [0.2, 0.0, 0.0]);
        for (view, dimensions) in [
            (View::Xy, 2),
            (View::Xy, 3),
            (View::Phase, 1),
            (View::Xt, 1),
        ] {
            let mut camera = camera(view, dimensions);
            camera.turn(0.3, -0.2);
            let back = camera.unproject(camera.project(r, v, r[0]), r);
            for k in 0..dimensions {
                assert!(
                    (back[k] - r[k]).abs() < 1e-12,
                    "{view:?} {dimensions}-D: {back:?}"
                );
            }
        }
    }

    #[test]
    fn a_cell_and_its_point_agree() {
        let canvas = Rect::new(10, 5, 40, 20);
        let bounds = camera(View::Xy, 2).bounds(canvas, 0.0);
        let (cx, cy) = cell_of(bounds, canvas, point_at(bounds, canvas, (17, 9)));
        assert!((cx - 17.5).abs() < 1e-9 && (cy - 9.5).abs() < 1e-9);
    }

    #[test]
    fn equal_aspect_keeps_units_square() {
        let canvas = Rect::new(0, 0, 60, 20);
        let (x, y) = camera(View::Xy, 2).bounds(canvas, 0.0);
        let per_column = (x[1] - x[0]) / 60.0;
        let per_half_row = (y[1] - y[0]) / 40.0;
        assert!((per_column / per_half_row - 1.0).abs() < 1e-12);
    }

    #[test]
    fn only_a_three_dimensional_view_turns() {
        let mut flat = camera(View::Xy, 2);
        flat.turn(1.0, 1.0);
        assert_eq!(flat.rotation, (0.5, 0.35));
        let mut solid = camera(View::Xy, 3);
        solid.turn(0.0, 10.0);
        assert_eq!(solid.rotation.1, 1.5, "pitch stops short of the pole");
    }
}
