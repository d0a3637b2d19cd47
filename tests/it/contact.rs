//! Collisions: walls and spheres under the contact models, the bounce heights, no tunnelling,
//! momentum in impacts, the energy ledger, and the errors of bad collision tables.

use ruch::core::motion::Bounces;
use ruch::core::{ContactModel, Integrator, Vector};
use ruch::lesson::{Lesson, SceneOverride};
use ruch::run::Run;

use crate::common::lesson;

const VERLET: Integrator = Integrator::Verlet(ruch::core::Verlet {
    start: ruch::core::VerletStart::Taylor,
    compensated: false,
    prediction: ruch::core::VelocityPrediction::OnePoint,
});

/// A ball of radius 0.1 m dropped from `height` m above a floor of restitution `e`.
fn ball(height: f64, e: f64, dt: f64) -> Lesson {
    lesson(&format!(
        r#"
[lesson]
id = "ball"
title = "ball"
summary = "test"
[sim]
dimensions = 1
dt = {dt:?}
gravity = [-9.81]
[[body]]
name = "ball"
mass = 0.5
position = [{:?}]
radius = 0.1
[[wall]]
point = [0.0]
normal = [1.0]
restitution = {e:?}
"#,
        height + 0.1
    ))
}

/// The heights of the first `keep` tops of the ball under `method` and `model`, over `steps`.
fn heights(lesson: &Lesson, method: Integrator, model: ContactModel, steps: u64) -> Vec<f64> {
    let changes = SceneOverride {
        contact: Some(model),
        ..SceneOverride::default()
    };
    let mut run = Run::new(lesson.scene_with::<1>(changes), &[method], lesson.dt);
    let contacts = run.scene.contacts.clone().unwrap();
    let mut bounces = Bounces::new(9.81, usize::MAX);
    let mut push = |run: &Run<1>| {
        let state = &run.lanes[0].state;
        let (gap, vn) = contacts.wall_gap(0, 0, &state.position()[0], &state.velocity()[0]);
        bounces.push(gap, vn);
    };
    push(&run);
    for _ in 0..steps {
        run.step();
        push(&run);
    }
    bounces.heights().to_vec()
}

/// e = 1 under the event model and Verlet, exact in free flight: every one of 100 bounces comes
/// back to the drop height to 1e-12 of it.
#[test]
fn elastic_bounces_keep_their_height_to_roundoff() {
    let lesson = ball(1.0, 1.0, 0.01);
    // A bounce of 1 m takes 2·√(2/9.81) = 0.903 s: 100 of them 90.3 s.
    let h = heights(&lesson, VERLET, ContactModel::Event, 9200);
    assert!(h.len() > 100, "{} tops", h.len());
    for (n, h) in h.iter().enumerate() {
        assert!((h - 1.0).abs() <= 1e-12, "bounce {n}: {h:e}");
    }
}

/// e < 1: the n-th height is e^{2n}·h₀ to roundoff, for every method exact in free flight.
#[test]
fn inelastic_bounces_fall_as_e_to_the_2n() {
    let e: f64 = 0.9;
    let lesson = ball(1.0, e, 0.01);
    for method in [VERLET, Integrator::RungeKutta4, Integrator::Yoshida4] {
        let h = heights(&lesson, method, ContactModel::Event, 800);
        assert!(h.len() > 20, "{method}: {} tops", h.len());
        for (n, h) in h.iter().enumerate().take(21) {
            let expected = e.powi(2 * n as i32);
            assert!(
                (h / expected - 1.0).abs() <= 1e-12,
                "{method}, bounce {n}: {h:e} against {expected:e}"
            );
        }
    }
}

/// Reflect, on the same ball: each bounce changes the height by O(dt), which halves with dt.
#[test]
fn reflect_changes_the_height_by_order_dt() {
    let change = |dt: f64| {
        let lesson = ball(1.0, 1.0, dt);
        let h = heights(&lesson, VERLET, ContactModel::Reflect, (2.0 / dt) as u64);
        (h[1] - h[0]).abs()
    };
    let (coarse, fine) = (change(0.01), change(0.005));
    assert!(coarse > 1e-4, "{coarse:e}");
    let ratio = coarse / fine;
    assert!(
        (1.5..3.0).contains(&ratio),
        "{coarse:e} / {fine:e} = {ratio}"
    );
}

/// A ball moving 10 radii a step at a wall, and two spheres closing 10 radii a step: under the
/// event model no method lets them through, at any step; they come back.
#[test]
fn nothing_tunnels_at_ten_radii_a_step() {
    let text = r#"
[lesson]
id = "fast"
title = "fast"
summary = "test"
[sim]
dimensions = 2
dt = 0.01
[[body]]
name = "a"
mass = 1.0
position = [0.5, 0.0]
velocity = [-10.0, 0.0]
radius = 0.01
[[body]]
name = "b"
mass = 2.0
position = [1.0, 0.0]
radius = 0.01
[[body]]
name = "c"
mass = 1.0
position = [2.0, 0.003]
velocity = [-20.0, 0.0]
radius = 0.01
[[wall]]
point = [0.0, 0.0]
normal = [1.0, 0.0]
[[collide]]
bodies = ["b", "c"]
"#;
    let lesson = lesson(text);
    for method in Integrator::EVERY {
        let mut run = Run::new(lesson.scene::<2>(), &[method], lesson.dt);
        for _ in 0..30 {
            run.step();
            let r = run.lanes[0].state.position();
            assert!(r[0].x >= 0.01 - 1e-12, "{method}: a at {}", r[0].x);
            assert!(r[2].x > r[1].x, "{method}: c passed b");
        }
        let v = run.lanes[0].state.velocity();
        assert!(v[0].x > 0.0 && v[2].x > 0.0, "{method}: {v:?}");
    }
}

/// Spheres colliding at angles, elastic and not: the total momentum is the same at every step
/// to roundoff, and the energy lost is the impacts' to roundoff (no forces: free flight is exact).
#[test]
fn impacts_keep_momentum_and_the_ledger_closes() {
    let text = r#"
[lesson]
id = "billiards"
title = "billiards"
summary = "test"
[sim]
dimensions = 2
dt = 0.01
[[body]]
name = "a"
mass = 1.0
position = [0.0, 0.0]
velocity = [3.0, 0.4]
radius = 0.2
[[body]]
name = "b"
mass = 2.5
position = [1.5, 0.15]
velocity = [-1.0, 0.0]
radius = 0.3
[[body]]
name = "c"
mass = 0.7
position = [3.0, -0.2]
velocity = [-2.0, 0.3]
radius = 0.25
[[collide]]
bodies = ["a", "b", "c"]
restitution = 0.6
"#;
    let lesson = lesson(text);
    for model in ContactModel::ALL {
        let changes = SceneOverride {
            contact: Some(model),
            ..SceneOverride::default()
        };
        for method in Integrator::EVERY {
            let mut run = Run::new(lesson.scene_with::<2>(changes), &[method], lesson.dt);
            let momentum = |run: &Run<2>| -> Vector<2> {
                let state = &run.lanes[0].state;
                (0..3)
                    .map(|b| state.velocity()[b] * run.scene.bodies.mass()[b])
                    .sum()
            };
            let (p0, e0) = (momentum(&run), run.energy(&run.lanes[0]));
            let mut worst: f64 = 0.0;
            for _ in 0..300 {
                run.step();
                worst = worst.max((momentum(&run) - p0).norm());
            }
            let end = run.energy(&run.lanes[0]);
            let ledger = (end.conserved() - e0.conserved()).abs() / e0.total();
            // XPBD's velocity is a difference of positions over a substep, (r − r_prev)/h: in
            // free flight alone its momentum drifts by 6e-13 and its energy by 9e-13 J here.
            let roundoff = if matches!(method, Integrator::Xpbd { .. }) {
                1e-10
            } else {
                1e-15
            };
            assert!(
                worst <= roundoff * 10.0,
                "{model:?} {method}: momentum {worst:e}"
            );
            assert!(end.impacts > 0.1, "{model:?} {method}: {}", end.impacts);
            assert!(
                ledger <= roundoff * 100.0,
                "{model:?} {method}: ledger {ledger:e}"
            );
        }
    }
}

/// e = 1 in free flight without gravity: the event model reverses the normal velocity exactly,
/// so the energy does not change by a bit.
#[test]
fn an_elastic_impact_in_free_flight_changes_no_energy() {
    let text = r#"
[lesson]
id = "box"
title = "box"
summary = "test"
[sim]
dimensions = 1
dt = 0.01
[[body]]
name = "a"
mass = 1.0
position = [0.5]
velocity = [-3.0]
[[wall]]
point = [0.0]
normal = [1.0]
[[wall]]
point = [1.0]
normal = [-1.0]
"#;
    let lesson = lesson(text);
    let mut run = Run::new(lesson.scene::<1>(), &[VERLET], lesson.dt);
    let e0 = run.energy(&run.lanes[0]).total();
    for _ in 0..1000 {
        run.step();
        assert_eq!(run.energy(&run.lanes[0]).total(), e0);
    }
}

/// The ledger of a ball with e < 1 under gravity: the energy plus the impacts' losses is E₀ to
/// Verlet's roundoff (exact in free flight), and the impacts took most of E₀.
#[test]
fn the_ledger_of_a_bouncing_ball_closes() {
    let lesson = ball(1.0, 0.8, 0.01);
    let mut run = Run::new(lesson.scene::<1>(), &[VERLET], lesson.dt);
    let e0 = run.energy(&run.lanes[0]);
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        run.step();
        let e = run.energy(&run.lanes[0]);
        worst = worst.max((e.conserved() - e0.conserved()).abs() / e0.total());
    }
    let end = run.energy(&run.lanes[0]);
    assert!(worst <= 1e-13, "{worst:e}");
    assert!(end.impacts > 0.5 * e0.total(), "{}", end.impacts);
}

/// Every bad collision table is an error at its place.
#[test]
fn bad_collision_tables_are_located_errors() {
    let base = |extra: &str| {
        format!(
            r#"[lesson]
id = "bad"
title = "bad"
summary = "test"
[sim]
dimensions = 2
dt = 0.01
[[body]]
name = "a"
mass = 1.0
position = [0.0, 1.0]
radius = 0.5
[[body]]
name = "b"
mass = 1.0
position = [2.0, 1.0]
radius = 0.5
{extra}"#
        )
    };
    let cases = [
        (
            "[[wall]]\npoint = [0.0, 0.0]\nnormal = [0.0, 0.0]\n",
            "test.toml:20:10: wall: normal must not be zero",
        ),
        (
            "[[wall]]\npoint = [0.0, 0.7]\nnormal = [0.0, 1.0]\n",
            "test.toml:18:1: body \"a\" starts inside this wall (0.2 m behind its surface)",
        ),
        (
            "[[wall]]\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\nrestitution = 1.5\n",
            "test.toml:21:15: wall: restitution must be a finite number in [0, 1] (it is 1.5)",
        ),
        (
            "[[collide]]\nbodies = [\"a\", \"b\"]\nrestitution = -0.1\n",
            "test.toml:20:15: collide: restitution must be a finite number in [0, 1]",
        ),
        (
            "[[body]]\nname = \"c\"\nmass = 1.0\nposition = [2.5, 1.0]\nradius = 0.5\n\
             [[collide]]\nbodies = [\"a\", \"b\", \"c\"]\n",
            "test.toml:24:21: collide: \"b\" and \"c\" start overlapping (0.5 m apart, radii 0.5 + 0.5 m)",
        ),
        (
            "[[body]]\nname = \"c\"\nmass = 1.0\nposition = [5.0, 1.0]\nradius = 0.0\n",
            "test.toml:22:10: body \"c\": radius must be a finite number > 0 (it is 0)",
        ),
        (
            "[[body]]\nname = \"c\"\nmass = 1.0\nposition = [5.0, 1.0]\n\
             [[collide]]\nbodies = [\"a\", \"c\"]\n",
            "test.toml:23:16: collide: body \"c\" needs a radius to collide as a sphere",
        ),
        (
            "[[collide]]\nbodies = [\"a\", \"b\"]\n[[collide]]\nbodies = [\"b\", \"a\"]\n",
            "test.toml:21:11: collide: body \"b\" is in another [[collide]] already",
        ),
    ];
    for (extra, expected) in cases {
        let error = Lesson::parse(&base(extra), "test.toml")
            .unwrap_err()
            .to_string();
        assert!(error.starts_with(expected), "{error}\nexpected {expected}");
    }
}

/// A ball of e = 0.5 bounces ever lower (Zeno's bounces, infinitely many in 2.5 s) and then rests
/// on the floor: under every method and model the run goes on, the ball stays out of the floor
/// to roundoff and comes to rest, and for Verlet the ledger still closes to roundoff.
#[test]
fn a_ball_comes_to_rest_on_the_floor() {
    let lesson = ball(1.0, 0.5, 0.01);
    for model in ContactModel::ALL {
        let changes = SceneOverride {
            contact: Some(model),
            ..SceneOverride::default()
        };
        for method in Integrator::EVERY {
            let mut run = Run::new(lesson.scene_with::<1>(changes), &[method], lesson.dt);
            let e0 = run.energy(&run.lanes[0]);
            run.advance(2000);
            let lane = &run.lanes[0];
            assert!(lane.is_running(), "{model:?} {method}");
            let (r, v) = (lane.state.position()[0].x, lane.state.velocity()[0].x);
            let end = run.energy(lane);
            let ledger = (end.conserved() - e0.conserved()).abs() / e0.total();
            assert!(
                (0.1 - 1e-9..0.11).contains(&r),
                "{model:?} {method}: at {r}"
            );
            assert_eq!(lane.state.impact_budget_spent(), 0, "{model:?} {method}");
            // Exact in free flight, the event model's rest is exact too; the first-order methods
            // lose or gain their own error in every step of resting (Euler-Cromer ½·m·g²·dt²),
            // and reflect never rests (it jitters at 2·g·dt).
            let exact_in_flight = matches!(
                method,
                Integrator::Verlet(_)
                    | Integrator::RungeKutta4
                    | Integrator::Yoshida4
                    | Integrator::ImplicitMidpoint
            );
            if model == ContactModel::Event && exact_in_flight {
                assert_eq!((r, v), (0.1, 0.0), "{method}");
                assert!(ledger <= 1e-15, "{method}: {ledger:e}");
            }
        }
    }
}

/// Projection (Jakobsen's): the ball's velocity after an impact is what its move implies, so it
/// does not bounce even off a wall of e = 1: under Verlet it rests on the floor from the step
/// after the impact, and every top after the drop is missing.
#[test]
fn projection_gives_restitution_zero() {
    let lesson = ball(1.0, 1.0, 0.01);
    let h = heights(&lesson, VERLET, ContactModel::Projection, 300);
    assert_eq!(h.len(), 1, "{h:?}");
    let changes = SceneOverride {
        contact: Some(ContactModel::Projection),
        ..SceneOverride::default()
    };
    let mut run = Run::new(lesson.scene_with::<1>(changes), &[VERLET], lesson.dt);
    run.advance(100);
    let state = &run.lanes[0].state;
    assert_eq!((state.position()[0].x, state.velocity()[0].x), (0.1, 0.0));
}

/// A box of 100 elastic balls (a 2-D gas): through 400 steps under the event model and Verlet,
/// no ball leaves the box or overlaps another beyond roundoff, no step runs out of impacts, and
/// the energy is E₀ to roundoff (e = 1, free flight exact).
#[test]
fn a_box_of_balls_keeps_its_energy_and_its_walls() {
    let mut text = String::from(
        "[lesson]\nid = \"gas\"\ntitle = \"t\"\nsummary = \"s\"\n[sim]\ndimensions = 2\n\
         dt = 0.002\n",
    );
    let mut names = Vec::new();
    for i in 0..100 {
        let (x, y) = (0.1 + 0.2 * (i % 10) as f64, 0.1 + 0.2 * (i / 10) as f64);
        let (vx, vy) = ((1.3 * i as f64).sin(), (2.1 * i as f64).cos());
        text += &format!(
            "[[body]]\nname = \"b{i}\"\nmass = {:?}\nposition = [{x:?}, {y:?}]\n\
             velocity = [{vx:?}, {vy:?}]\nradius = 0.05\n",
            1.0 + (i % 3) as f64
        );
        names.push(format!("\"b{i}\""));
    }
    for (point, normal) in [
        ("[0.0, 0.0]", "[1.0, 0.0]"),
        ("[0.0, 0.0]", "[0.0, 1.0]"),
        ("[2.0, 2.0]", "[-1.0, 0.0]"),
        ("[2.0, 2.0]", "[0.0, -1.0]"),
    ] {
        text += &format!("[[wall]]\npoint = {point}\nnormal = {normal}\n");
    }
    text += &format!("[[collide]]\nbodies = [{}]\n", names.join(", "));
    let lesson = lesson(&text);
    let mut run = Run::new(lesson.scene::<2>(), &[VERLET], lesson.dt);
    let e0 = run.energy(&run.lanes[0]).total();
    for _ in 0..400 {
        run.step();
        let r = run.lanes[0].state.position();
        for (a, p) in r.iter().enumerate() {
            assert!(
                p.iter().all(|&x| (0.05 - 1e-9..=1.95 + 1e-9).contains(&x)),
                "{a}: {p}"
            );
            for (b, q) in r.iter().enumerate().skip(a + 1) {
                assert!((p - q).norm() >= 0.1 - 1e-9, "{a} and {b} overlap");
            }
        }
    }
    let lane = &run.lanes[0];
    assert_eq!(lane.state.impact_budget_spent(), 0);
    let end = run.energy(lane);
    assert!(end.impacts.abs() < 1e-12, "{}", end.impacts);
    assert!(
        (end.total() - e0).abs() <= 1e-12 * e0,
        "{} against {e0}",
        end.total()
    );
}
