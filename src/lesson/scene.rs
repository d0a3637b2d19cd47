//! A lesson becomes a scene: its bodies and force terms in the lesson's dimension, with what the
//! app changed applied (critical damping), the lesson itself left as written.

use super::{ExactFit, Lesson};
use crate::core::{
    Bodies, ContactModel, Contacts, Drive, Exact, ForceTerm, Forces, Forcing, Gravitation,
    Oscillator, Shake, Spring, SpringLaw, Vector, Wall,
};
use crate::scene::Scene;

/// What the app changes in a lesson's scene without changing the lesson: it is applied where the
/// lesson becomes a scene, so the lesson itself stays as written.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SceneOverride {
    /// A damper value for one spring: (spring index, damping in N·s/m).
    pub spring_damping: Option<(usize, f64)>,
    /// The contact model instead of the lesson's (`--contact`, the app's key).
    pub contact: Option<ContactModel>,
}

/// Why a lesson has no critical damping to switch to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoCriticalDamping {
    /// Critical damping is defined here for a single oscillator only.
    NotAnOscillator,
    /// The drag alone already damps the oscillator critically or more.
    DragSuffices,
}

impl Lesson {
    /// ζ = (c + drag)/(2√(k·m)) of a single oscillator, with `changes` applied; `None` for other
    /// scenes.
    pub fn damping_ratio(&self, changes: SceneOverride) -> Option<f64> {
        let Some(ExactFit::Harmonic { body, spring }) = self.exact else {
            return None;
        };
        let s = &self.springs[spring];
        let damping = match changes.spring_damping {
            Some((changed, c)) if changed == spring => c,
            _ => s.damping,
        };
        let mass = self.bodies[body].mass?;
        Some((damping + self.drag) / (2.0 * (s.stiffness * mass).sqrt()))
    }

    /// The override that damps a single oscillator critically (ζ = 1): its spring's damper set to
    /// c = 2√(k·m) − drag.
    pub fn critical_damping(&self) -> Result<SceneOverride, NoCriticalDamping> {
        let Some(ExactFit::Harmonic { body, spring }) = self.exact else {
            return Err(NoCriticalDamping::NotAnOscillator);
        };
        let mass = self.bodies[body].mass.unwrap_or(1.0);
        let critical = 2.0 * (self.springs[spring].stiffness * mass).sqrt();
        if self.drag >= critical {
            return Err(NoCriticalDamping::DragSuffices);
        }
        Ok(SceneOverride {
            spring_damping: Some((spring, critical - self.drag)),
            contact: None,
        })
    }

    /// The scene in `D` dimensions; `D` must be [`Lesson::dimensions`].
    pub fn scene<const D: usize>(&self) -> Scene<D> {
        self.scene_with(SceneOverride::default())
    }

    /// The scene in `D` dimensions with `changes` applied.
    pub fn scene_with<const D: usize>(&self, changes: SceneOverride) -> Scene<D> {
        assert_eq!(
            D, self.dimensions,
            "a lesson becomes a scene in its own dimension"
        );
        let mut spring_defs = self.springs.clone();
        if let Some((spring, damping)) = changes.spring_damping {
            spring_defs[spring].damping = damping;
        }
        let vector = |v: &[f64; 3]| Vector::<D>::from_fn(|i, _| v[i]);
        let bodies = Bodies::new(self.bodies.iter().map(|b| b.mass));
        let position: Vec<_> = self.bodies.iter().map(|b| vector(&b.position)).collect();
        let velocity: Vec<_> = self.bodies.iter().map(|b| vector(&b.velocity)).collect();
        let springs = spring_defs
            .iter()
            .map(|s| Spring {
                a: s.a,
                b: s.b,
                law: SpringLaw {
                    stiffness: s.stiffness,
                    rest_length: s.rest_length,
                    damping: s.damping,
                },
            })
            .collect();
        let gravity = vector(&self.gravity);
        let drives: Vec<Drive<D>> = self
            .drives
            .iter()
            .map(|d| Drive {
                body: d.body,
                amplitude: vector(&d.amplitude),
                angular_frequency: d.angular_frequency,
                phase: d.phase,
            })
            .collect();
        let shakes = self
            .shakes
            .iter()
            .map(|s| Shake {
                body: s.body,
                centre: position[s.body],
                amplitude: vector(&s.amplitude),
                angular_frequency: s.angular_frequency,
                phase: s.phase,
            })
            .collect();
        let gravitation = self.gravitation.iter().map(|g| {
            ForceTerm::Gravitation(Gravitation {
                bodies: g.bodies.clone(),
                mass: g.masses.clone(),
                constant: g.constant,
                softening: g.softening,
            })
        });
        let forces = Forces::new(
            [
                ForceTerm::Gravity(gravity),
                ForceTerm::Drag(self.drag),
                ForceTerm::Springs(springs),
                ForceTerm::Drives(drives.clone()),
            ]
            .into_iter()
            .chain(gravitation),
        )
        .shaking(shakes);
        let exact = self.exact.map(|fit| match fit {
            ExactFit::FreeFall => Exact::FreeFall {
                gravity,
                position: position.clone(),
                velocity: velocity.clone(),
                fixed: (0..bodies.len()).map(|i| bodies.is_fixed(i)).collect(),
            },
            ExactFit::Harmonic { body, spring } => {
                let s = &spring_defs[spring];
                let anchor = if s.a == body { s.b } else { s.a };
                let mass = bodies.mass()[body];
                let equilibrium = position[anchor] + gravity * (mass / s.stiffness);
                Exact::Harmonic {
                    oscillator: Oscillator {
                        body,
                        equilibrium,
                        omega: (s.stiffness / mass).sqrt(),
                        gamma: (s.damping + self.drag) / mass,
                        displacement: position[body] - equilibrium,
                        velocity: velocity[body],
                        drive: drives.first().map(|d| Forcing {
                            acceleration: d.amplitude / mass,
                            angular_frequency: d.angular_frequency,
                            phase: d.phase,
                        }),
                    },
                    position: position.clone(),
                }
            }
        });
        let contacts = self.contacts.as_ref().map(|c| Contacts {
            model: changes.contact.unwrap_or(c.model),
            walls: c
                .walls
                .iter()
                .map(|w| Wall {
                    point: vector(&w.point),
                    normal: vector(&w.normal),
                    restitution: w.restitution,
                })
                .collect(),
            radius: c.radius.clone(),
            group: c.group.clone(),
            restitution: c.restitution.clone(),
        });
        Scene {
            names: self.bodies.iter().map(|b| b.name.clone()).collect(),
            bodies,
            position,
            velocity,
            forces,
            contacts,
            exact,
        }
    }
}
