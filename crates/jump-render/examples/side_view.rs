//! Draws the A1 standing in front of a 10 cm block and writes `side_view.png` (or the path
//! given as the first argument): `cargo run -p jump-render --example side_view -- out.png`.

use jump_render::{Frame, Obstacle, View, render_side_view};

fn main() -> Result<(), jump_render::Error> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "side_view.png".into());
    let robot = a1_model::Robot::a1();
    let stand = Frame::from_planar(
        0.0,
        robot.nominal_standing_height_m(),
        0.0,
        robot.home_pose(),
    );
    let img = render_side_view(
        &robot,
        &stand,
        &[Obstacle::block(0.35, 0.05, 0.1)],
        &View::default(),
    )?;
    img.write_png(&path)
}
