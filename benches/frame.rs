//! Rendering one frame: three panes at 200×60 with full trails (target: well under 2 ms).
//! `cargo bench --bench frame`

use divan::Bencher;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::widgets::Widget;
use ruch::tui::{App, Options, lessons_with};

fn main() {
    divan::main();
}

/// An app on a built-in lesson that has run long enough to fill every trail.
fn warmed_up(id: &str) -> App {
    let (lessons, current) = lessons_with(ruch::lesson::builtin(id));
    let mut app = App::new(lessons, current, Options::default(), (200, 60));
    let steps = app.steps_per_run() - 1;
    for _ in 0..steps {
        app.step();
    }
    app
}

#[divan::bench(args = ["free-fall", "oscillator", "spring-chain"])]
fn frame_200x60(bencher: Bencher, lesson: &str) {
    let app = warmed_up(lesson);
    let area = Rect::new(0, 0, 200, 60);
    let mut buf = Buffer::empty(area);
    bencher.bench_local(|| {
        buf.reset();
        (&app).render(area, &mut buf);
    });
}
