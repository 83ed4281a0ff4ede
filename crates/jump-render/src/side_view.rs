//! The sagittal (x-z) picture: floor, obstacles, legs and trunk, seen from the robot's right
//! side (world +x to the right, +z up; right legs near, left legs far and faded).

use a1_model::Robot;

use crate::error::{Error, Result};
use crate::frame::{Frame, Obstacle};
use crate::image::{RgbImage, convex_hull};
use crate::skeleton::Skeleton;
use crate::view::{Colour, Framing, View, Window};

fn skeletons(robot: &Robot, frames: &[Frame], view: &View) -> Result<Vec<Skeleton>> {
    frames
        .iter()
        .enumerate()
        .map(|(i, f)| Skeleton::new_indexed(robot, f, view.trunk_box_m, i))
        .collect()
}

fn check_obstacles(obstacles: &[Obstacle]) -> Result<()> {
    obstacles
        .iter()
        .enumerate()
        .try_for_each(|(i, o)| o.check(i))
}

fn window_of(skeletons: &[Skeleton], obstacles: &[Obstacle], view: &View) -> Result<Window> {
    if skeletons.is_empty() {
        return Err(Error::NoFrames);
    }
    let (w, h) = (f64::from(view.width_px), f64::from(view.height_px));
    let (x_min_m, z_min_m, m_per_px) = match view.framing {
        Framing::Fixed {
            x_min_m,
            z_min_m,
            m_per_px,
        } => (x_min_m, z_min_m, m_per_px),
        Framing::Follow { z_min_m, m_per_px } => {
            let mean_x = skeletons.iter().map(|s| s.base_m.x).sum::<f64>() / skeletons.len() as f64;
            (mean_x - 0.5 * w * m_per_px, z_min_m, m_per_px)
        }
        Framing::Auto => {
            let (mut x0, mut x1, mut z0, mut z1) = (f64::MAX, f64::MIN, 0.0_f64, 0.0_f64);
            for s in skeletons {
                for p in s.points() {
                    x0 = x0.min(p.x - s.foot_radius_m);
                    x1 = x1.max(p.x + s.foot_radius_m);
                    z0 = z0.min(p.z - s.foot_radius_m);
                    z1 = z1.max(p.z + s.foot_radius_m);
                }
            }
            for o in obstacles {
                if o.x_max_m >= x0 && o.x_min_m <= x1 {
                    z1 = z1.max(o.height_m);
                }
            }
            let m = view.margin_m;
            let (x0, x1, z0, z1) = (x0 - m, x1 + m, z0 - m, z1 + m);
            let scale = ((x1 - x0) / w).max((z1 - z0) / h).max(1e-6);
            let xc = 0.5 * (x0 + x1);
            let zc = 0.5 * (z0 + z1);
            (xc - 0.5 * w * scale, zc - 0.5 * h * scale, scale)
        }
    };
    Ok(Window {
        x_min_m,
        z_min_m,
        m_per_px,
        width_px: view.width_px,
        height_px: view.height_px,
    })
}

/// The window [`View::framing`] gives for a set of frames (all of them in one fixed window:
/// with [`Framing::Auto`] the union of the robot's extents, with [`Framing::Follow`] centred on
/// the mean trunk x).
///
/// # Errors
///
/// [`Error::NoFrames`], and the errors of [`View::check`], [`Frame::checked`] and
/// [`Obstacle::check`].
pub fn window_for(
    robot: &Robot,
    frames: &[Frame],
    obstacles: &[Obstacle],
    view: &View,
) -> Result<Window> {
    view.check()?;
    check_obstacles(obstacles)?;
    let sk = skeletons(robot, frames, view)?;
    window_of(&sk, obstacles, view)
}

fn fade(c: Colour, towards: Colour, amount: f64) -> Colour {
    let mut out = c;
    for (o, t) in out.iter_mut().zip(towards) {
        *o = (f64::from(*o) * (1.0 - amount) + f64::from(t) * amount).round() as u8;
    }
    out
}

fn draw(sk: &Skeleton, obstacles: &[Obstacle], view: &View, win: &Window) -> Result<RgbImage> {
    let c = &view.colours;
    let mut img = RgbImage::new(win.width_px, win.height_px, c.background)?;
    // floor: everything whose pixel centre is below z = 0, and a 2 px line at z = 0
    let rows: Vec<u32> = (0..win.height_px).collect();
    let floor_start = rows
        .iter()
        .position(|&r| win.row_z_m(r) < 0.0)
        .map_or(win.height_px, |p| p as u32);
    img.fill_rows_cols(0..win.width_px, floor_start..win.height_px, c.ground);
    img.fill_rows_cols(
        0..win.width_px,
        floor_start.saturating_sub(1)..floor_start.saturating_add(1),
        c.ground_line,
    );
    // obstacles, lowest first, so that a taller box overlapping a lower one (the left and
    // right blocks under a pair of feet) hides the lower one's outline
    let mut by_height: Vec<&Obstacle> = obstacles.iter().collect();
    by_height.sort_by(|a, b| a.height_m.total_cmp(&b.height_m));
    for o in by_height {
        let corners = [
            win.to_px(o.x_min_m, 0.0),
            win.to_px(o.x_max_m, 0.0),
            win.to_px(o.x_max_m, o.height_m),
            win.to_px(o.x_min_m, o.height_m),
        ];
        img.convex_polygon(&corners, c.obstacle);
        for k in 0..4 {
            img.capsule(corners[k], corners[(k + 1) % 4], 0.5, c.obstacle_edge);
        }
    }
    let px = |p: &nalgebra::Vector3<f64>| win.to_px(p.x, p.z);
    let foot_r = (sk.foot_radius_m / win.m_per_px).max(1.5);
    let leg_r = 0.5 * view.leg_width_px;
    let draw_leg = |img: &mut RgbImage, i: usize, far: bool| {
        let amount = if far { view.far_side_fade } else { 0.0 };
        let (leg, joint, foot) = (
            fade(c.leg, c.background, amount),
            fade(c.joint, c.background, amount),
            fade(c.foot, c.background, amount),
        );
        let (trunk, trunk_edge) = (
            fade(c.trunk, c.background, amount),
            fade(c.trunk_edge, c.background, amount),
        );
        let l = &sk.legs[i];
        let hip_r = view.hip_radius_m / win.m_per_px;
        img.disc(px(&l.thigh_m), hip_r, trunk_edge);
        img.disc(
            px(&l.thigh_m),
            (hip_r - view.outline_width_px).max(0.0),
            trunk,
        );
        img.capsule(px(&l.hip_m), px(&l.thigh_m), leg_r, leg);
        img.capsule(px(&l.thigh_m), px(&l.knee_m), 1.5 * leg_r, leg);
        img.capsule(px(&l.knee_m), px(&l.foot_m), leg_r, leg);
        img.disc(px(&l.foot_m), foot_r, foot);
        img.disc(px(&l.thigh_m), view.joint_radius_px, joint);
        img.disc(px(&l.knee_m), view.joint_radius_px, joint);
    };
    // far side (left legs: y > 0) first, then the trunk, then the near side
    for (i, leg) in a1_model::Leg::ALL.iter().enumerate() {
        if leg.is_left() {
            draw_leg(&mut img, i, true);
        }
    }
    let hull = convex_hull(&sk.trunk_corners_m.map(|p| px(&p)));
    img.convex_polygon(&hull, c.trunk);
    for k in 0..hull.len() {
        img.capsule(
            hull[k],
            hull[(k + 1) % hull.len()],
            0.5 * view.outline_width_px,
            c.trunk_edge,
        );
    }
    for (i, leg) in a1_model::Leg::ALL.iter().enumerate() {
        if !leg.is_left() {
            draw_leg(&mut img, i, false);
        }
    }
    Ok(img)
}

/// Draws `frame` in a given window (see [`window_for`]); the image is `window`'s size.
///
/// # Errors
///
/// The errors of [`View::check`], [`Frame::checked`] and [`Obstacle::check`];
/// [`Error::NonFinite`]/[`Error::BadViewSetting`] for a window with a bad scale.
pub fn render_side_view_in(
    robot: &Robot,
    frame: &Frame,
    obstacles: &[Obstacle],
    view: &View,
    window: &Window,
) -> Result<RgbImage> {
    view.check()?;
    check_obstacles(obstacles)?;
    if !(window.m_per_px.is_finite() && window.x_min_m.is_finite() && window.z_min_m.is_finite()) {
        return Err(Error::NonFinite {
            what: "window".into(),
        });
    }
    if window.m_per_px <= 0.0 {
        return Err(Error::BadViewSetting {
            field: "window.m_per_px",
            value: window.m_per_px,
            rule: "must be > 0",
        });
    }
    let sk = Skeleton::new(robot, frame, view.trunk_box_m)?;
    draw(&sk, obstacles, view, window)
}

/// The side view of one pose: a `view.width_px` x `view.height_px` image.
///
/// # Errors
///
/// The errors of [`View::check`] (zero size, bad scale), [`Frame::checked`] (NaN pose) and
/// [`Obstacle::check`].
pub fn render_side_view(
    robot: &Robot,
    frame: &Frame,
    obstacles: &[Obstacle],
    view: &View,
) -> Result<RgbImage> {
    let win = window_for(robot, std::slice::from_ref(frame), obstacles, view)?;
    let sk = Skeleton::new(robot, frame, view.trunk_box_m)?;
    draw(&sk, obstacles, view, &win)
}

/// The side views of all `frames` in one fixed window (an animation's frames).
///
/// # Errors
///
/// As [`window_for`].
pub fn render_sequence(
    robot: &Robot,
    frames: &[Frame],
    obstacles: &[Obstacle],
    view: &View,
) -> Result<Vec<RgbImage>> {
    view.check()?;
    check_obstacles(obstacles)?;
    let sk = skeletons(robot, frames, view)?;
    let win = window_of(&sk, obstacles, view)?;
    sk.iter().map(|s| draw(s, obstacles, view, &win)).collect()
}

/// Indices of `n` evenly spaced frames out of `len` (first and last included when `n >= 2`).
pub fn strip_indices(len: usize, n: usize) -> Result<Vec<usize>> {
    if n == 0 || n > len {
        return Err(Error::StripCount {
            asked: n,
            available: len,
        });
    }
    if n == 1 {
        return Ok(vec![0]);
    }
    Ok((0..n)
        .map(|i| ((i * (len - 1)) as f64 / (n - 1) as f64).round() as usize)
        .collect())
}

/// `n` evenly spaced frames (see [`strip_indices`]) side by side, each a `view.width_px` x
/// `view.height_px` panel in one fixed world window (so the motion shows): an image
/// `n * view.width_px` wide, with a 1 px separator line at each panel's left edge but the
/// first.
///
/// # Errors
///
/// [`Error::StripCount`] if `n` is 0 or more than `frames.len()`, [`Error::TooLarge`] if the
/// strip is wider than [`MAX_SIDE_PX`](crate::MAX_SIDE_PX), and the errors of [`window_for`].
pub fn snapshot_strip(
    robot: &Robot,
    frames: &[Frame],
    obstacles: &[Obstacle],
    n: usize,
    view: &View,
) -> Result<RgbImage> {
    view.check()?;
    check_obstacles(obstacles)?;
    let idx = strip_indices(frames.len(), n)?;
    let width = u64::from(view.width_px) * n as u64;
    crate::view::check_size(width, u64::from(view.height_px))?;
    let sk = skeletons(robot, frames, view)?;
    let chosen: Vec<Skeleton> = idx.iter().map(|&i| sk[i]).collect();
    let win = window_of(&chosen, obstacles, view)?;
    let mut strip = RgbImage::new(width as u32, view.height_px, view.colours.background)?;
    for (k, s) in chosen.iter().enumerate() {
        let panel = draw(s, obstacles, view, &win)?;
        let col = k as u32 * view.width_px;
        strip.paste(&panel, col, 0);
        if k > 0 {
            strip.fill_rows_cols(col..col + 1, 0..view.height_px, view.colours.separator);
        }
    }
    Ok(strip)
}
