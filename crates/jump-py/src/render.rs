//! `render()`: the env's current state drawn from the side by jump-render (the robot's links
//! from the kinematics; MuJoCo's renderer needs OpenGL, which CPU-only machines lack).

use jump_env::JumpEnv;
use jump_render::{Frame, Framing, Obstacle, RgbImage, View, render_side_view};

use crate::errors::{Error, Result};

/// World x at the left image edge, m: the robot starts near x = 0 and jumps forward at most
/// about 1 m, so the fixed window spans x in [-0.5, 1.5] m whatever the image width.
const WINDOW_X_MIN_M: f64 = -0.5;
/// Width of the window, m.
const WINDOW_WIDTH_M: f64 = 2.0;
/// World z at the bottom image edge, m (a strip of floor shows).
const WINDOW_Z_MIN_M: f64 = -0.1;

/// The view `render()` uses: a fixed world window `[-0.5, 1.5]` m wide (so the jump's motion
/// shows frame to frame), the floor 0.1 m above the bottom edge, same scale in x and z.
pub(crate) fn env_view(width_px: u32, height_px: u32) -> View {
    View {
        width_px,
        height_px,
        framing: Framing::Fixed {
            x_min_m: WINDOW_X_MIN_M,
            z_min_m: WINDOW_Z_MIN_M,
            m_per_px: WINDOW_WIDTH_M / f64::from(width_px.max(1)),
        },
        ..View::default()
    }
}

/// Draws the env's current state (or, between episodes, the last episode's final state) with
/// its episode's blocks and platform.
///
/// # Errors
///
/// [`Error::NoState`] before the first `reset`; [`Error::Render`] for a bad size or a
/// non-finite state.
pub(crate) fn render_env(env: &JumpEnv, width_px: u32, height_px: u32) -> Result<RgbImage> {
    let state = env.robot_state().ok_or(Error::NoState)?;
    let q = state.base_quat.quaternion();
    let frame = Frame {
        base_pos_world_m: [
            state.base_pos_world.x,
            state.base_pos_world.y,
            state.base_pos_world.z,
        ],
        base_quat_wxyz: [q.w, q.i, q.j, q.k],
        q_rad: state.q,
    };
    let mut obstacles = Vec::new();
    if let Some(scene) = env.scene_settings() {
        for b in &scene.blocks {
            obstacles.push(Obstacle::block(
                b.center_xy_m[0],
                b.half_size_xy_m[0],
                b.height_m,
            ));
        }
        if let Some(p) = &scene.platform {
            obstacles.push(Obstacle::platform(p.near_edge_x_m, p.length_m, p.height_m));
        }
    }
    Ok(render_side_view(
        env.robot(),
        &frame,
        &obstacles,
        &env_view(width_px, height_px),
    )?)
}
