//! `jumpctl render`: a jump drawn from the side (jump-render: the robot's links from the
//! kinematics; MuJoCo's renderer needs OpenGL, which these CPU-only machines lack) as a
//! snapshot strip (`strip.png`, like the paper's Fig. 6) and an animated GIF (`jump.gif`), from
//! a jump-trajopt trajectory file or a `jumpctl eval --traces` episode trace.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use a1_model::{JointId, NUM_JOINTS, PlanarPose, Robot};
use anyhow::{Context, bail};
use jump_data::{Block, JumpTrajectory, Platform};
use jump_render::{Frame, Obstacle, View, render_sequence, snapshot_strip, write_gif};
use serde::Deserialize;

/// Arguments of `jumpctl render`.
#[derive(clap::Args, Debug)]
#[command(group = clap::ArgGroup::new("source").required(true).args(["trajectory", "trace"]))]
pub(crate) struct RenderArgs {
    /// A jump-trajopt trajectory file (e.g. `assets/trajectories/jump_x0.60_z0.20.json`): its
    /// 1 ms samples, with the landing platform of a raised goal (placed as the env places it).
    #[arg(long)]
    trajectory: Option<PathBuf>,
    /// An episode trace `episode_<k>.csv` of `jumpctl eval --traces`; the JSON sidecar beside it
    /// gives the blocks and the platform.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Output folder (created): `strip.png` and `jump.gif`.
    #[arg(long)]
    out: PathBuf,
    /// Snapshots in the strip (evenly spaced, first and last included).
    #[arg(long, default_value_t = 6)]
    frames: usize,
    /// GIF frame rate: every k-th tick with k = round(1 / (fps * tick)); GIF delays are whole
    /// hundredths of a second, so 25 fps (4/100 s) is exact.
    #[arg(long, default_value_t = 25.0)]
    fps: f64,
    /// Width of the GIF and of each strip panel (pixels).
    #[arg(long, default_value_t = 480)]
    width: u32,
    /// Height of the GIF and the strip (pixels).
    #[arg(long, default_value_t = 320)]
    height: u32,
    /// A TOML file of jump-render `View` settings (framing, colours, widths); `--width` and
    /// `--height` override its size.
    #[arg(long)]
    view: Option<PathBuf>,
    /// Write no GIF (the strip only).
    #[arg(long)]
    no_gif: bool,
}

/// The frames of a jump, their tick, and the scene.
struct Jump {
    frames: Vec<Frame>,
    /// Time of each frame, s.
    times_s: Vec<f64>,
    tick_s: f64,
    obstacles: Vec<Obstacle>,
}

/// The landing platform for a raised goal, as jump-env places it
/// (`jump_data::Platform::behind_landing`).
fn trajectory_platform(robot: &Robot, traj: &JumpTrajectory) -> Option<Obstacle> {
    if traj.goal.z_m <= 0.0 {
        return None;
    }
    let q = traj.fine.q_rad.last()?;
    let [x_m, z_m, pitch_rad] = traj.landing_trunk;
    let goal = PlanarPose {
        x_m,
        z_m,
        pitch_rad,
    };
    let p = Platform::behind_landing(robot, &goal, q, traj.goal.z_m);
    Some(Obstacle::platform(p.near_edge_x_m, p.length_m, p.height_m))
}

fn from_trajectory(robot: &Robot, path: &Path) -> anyhow::Result<Jump> {
    let traj = JumpTrajectory::load(path).with_context(|| format!("reading {}", path.display()))?;
    traj.check_robot(robot, &path.display().to_string())?;
    let s = &traj.fine;
    let frames = s
        .trunk
        .iter()
        .zip(&s.q_rad)
        .map(|(t, q)| Frame::from_planar(t[0], t[1], t[2], *q))
        .collect();
    Ok(Jump {
        frames,
        times_s: s.t_s.clone(),
        tick_s: s.dt_s,
        obstacles: trajectory_platform(robot, &traj).into_iter().collect(),
    })
}

/// The part of the trace's JSON sidecar that the picture needs (other fields are ignored).
#[derive(Deserialize)]
struct SidecarScene {
    /// The robot the trace was recorded on (empty in traces that do not record it).
    #[serde(default)]
    robot: String,
    #[serde(default)]
    blocks: Vec<Block>,
    #[serde(default)]
    platform: Option<Platform>,
}

fn from_trace(robot: &Robot, path: &Path) -> anyhow::Result<Jump> {
    let sidecar = path.with_extension("json");
    let scene: SidecarScene = serde_json::from_str(
        &std::fs::read_to_string(&sidecar)
            .with_context(|| format!("reading the trace's sidecar {}", sidecar.display()))?,
    )
    .with_context(|| format!("parsing {}", sidecar.display()))?;
    if !scene.robot.is_empty() && scene.robot != robot.name() {
        bail!(
            "{} was recorded on robot `{}`, not on robot `{}` (pass its folder with --robot)",
            path.display(),
            scene.robot,
            robot.name()
        );
    }
    let mut obstacles: Vec<Obstacle> = scene
        .blocks
        .iter()
        .map(|b| Obstacle::block(b.center_xy_m[0], b.half_size_xy_m[0], b.height_m))
        .collect();
    if let Some(p) = scene.platform {
        obstacles.push(Obstacle::platform(p.near_edge_x_m, p.length_m, p.height_m));
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let header: HashMap<&str, usize> = lines
        .next()
        .with_context(|| format!("{}: empty file", path.display()))?
        .split(',')
        .enumerate()
        .map(|(i, h)| (h.trim(), i))
        .collect();
    let column = |name: &str| {
        header.get(name).copied().with_context(|| {
            format!(
                "{}: no column `{name}` (see docs/trace-format.md)",
                path.display()
            )
        })
    };
    let base: Vec<usize> = [
        "base_x_m", "base_y_m", "base_z_m", "base_qw", "base_qx", "base_qy", "base_qz",
    ]
    .into_iter()
    .map(column)
    .collect::<anyhow::Result<_>>()?;
    let joints: Vec<usize> = JointId::ALL
        .iter()
        .map(|j| column(&format!("q_{}_rad", j.short_name())))
        .collect::<anyhow::Result<_>>()?;
    let t_col = column("t_s")?;
    let mut frames = Vec::new();
    let mut times = Vec::new();
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let cells: Vec<&str> = line.split(',').collect();
        let num = |i: usize| -> anyhow::Result<f64> {
            let cell = cells.get(i).with_context(|| {
                format!(
                    "{} row {}: only {} cells",
                    path.display(),
                    k + 2,
                    cells.len()
                )
            })?;
            cell.trim().parse::<f64>().with_context(|| {
                format!("{} row {}: `{cell}` is not a number", path.display(), k + 2)
            })
        };
        let mut q_rad = [0.0; NUM_JOINTS];
        for (q, &i) in q_rad.iter_mut().zip(&joints) {
            *q = num(i)?;
        }
        frames.push(Frame {
            base_pos_world_m: [num(base[0])?, num(base[1])?, num(base[2])?],
            base_quat_wxyz: [num(base[3])?, num(base[4])?, num(base[5])?, num(base[6])?],
            q_rad,
        });
        times.push(num(t_col)?);
    }
    if frames.len() < 2 {
        bail!("{}: {} rows, need at least 2", path.display(), frames.len());
    }
    let tick_s = (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64;
    if !(tick_s.is_finite() && tick_s > 0.0) {
        bail!("{}: t_s does not increase", path.display());
    }
    Ok(Jump {
        frames,
        times_s: times,
        tick_s,
        obstacles,
    })
}

/// Draws the snapshot strip (`frames` snapshots, default view) of an episode trace into
/// `out_png`; returns the strip's size in pixels.
///
/// # Errors
/// As `jumpctl render --trace`.
#[cfg(feature = "mujoco")]
pub(crate) fn strip_of_trace(
    robot: &Robot,
    trace: &Path,
    frames: usize,
    out_png: &Path,
) -> anyhow::Result<(u32, u32)> {
    let jump = from_trace(robot, trace)?;
    let strip = snapshot_strip(
        robot,
        &jump.frames,
        &jump.obstacles,
        frames,
        &View::default(),
    )
    .with_context(|| format!("drawing the strip of {}", trace.display()))?;
    strip
        .write_png(out_png)
        .with_context(|| format!("writing {}", out_png.display()))?;
    Ok((strip.width, strip.height))
}

fn read_view(args: &RenderArgs) -> anyhow::Result<View> {
    let mut view = match &args.view {
        Some(p) => toml::from_str(
            &std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
        )
        .with_context(|| format!("parsing the view settings {}", p.display()))?,
        None => View::default(),
    };
    view.width_px = args.width;
    view.height_px = args.height;
    view.check().context("view settings")?;
    Ok(view)
}

pub(crate) fn run(args: &RenderArgs, robot: &super::Robot) -> anyhow::Result<()> {
    let folder = robot.load()?;
    let robot = folder.robot();
    let view = read_view(args)?;
    let (jump, source) = match (&args.trajectory, &args.trace) {
        (Some(p), None) => (from_trajectory(robot, p)?, p),
        (None, Some(p)) => (from_trace(robot, p)?, p),
        _ => bail!("give exactly one of --trajectory and --trace"),
    };
    if !(args.fps.is_finite() && args.fps > 0.0) {
        bail!("--fps {}: must be > 0", args.fps);
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let n = jump.frames.len();
    let duration_s = jump.tick_s * (n - 1) as f64;

    let strip = snapshot_strip(robot, &jump.frames, &jump.obstacles, args.frames, &view)
        .with_context(|| format!("drawing the strip of {}", source.display()))?;
    let strip_path = args.out.join("strip.png");
    strip
        .write_png(&strip_path)
        .with_context(|| format!("writing {}", strip_path.display()))?;
    let times: Vec<String> = jump_render::strip_indices(n, args.frames)?
        .iter()
        .map(|&i| format!("{:.3}", jump.times_s[i]))
        .collect();
    println!(
        "wrote {} ({}x{} px: {} snapshots at t = {} s)",
        strip_path.display(),
        strip.width,
        strip.height,
        args.frames,
        times.join(", ")
    );

    if !args.no_gif {
        let every = (1.0 / (args.fps * jump.tick_s)).round().max(1.0) as usize;
        let mut picked: Vec<Frame> = jump.frames.iter().step_by(every).copied().collect();
        if (n - 1) % every != 0 {
            picked.push(jump.frames[n - 1]);
        }
        let images = render_sequence(robot, &picked, &jump.obstacles, &view)
            .with_context(|| format!("drawing the animation of {}", source.display()))?;
        let gif_path = args.out.join("jump.gif");
        write_gif(&gif_path, &images, args.fps)
            .with_context(|| format!("writing {}", gif_path.display()))?;
        let delay_cs = jump_render::gif_delay_cs(args.fps)?;
        println!(
            "wrote {} ({}x{} px, {} frames: every {} tick(s) of {} ms over {:.3} s, {} ms per frame)",
            gif_path.display(),
            view.width_px,
            view.height_px,
            images.len(),
            every,
            jump.tick_s * 1e3,
            duration_s,
            10 * u32::from(delay_cs)
        );
    }
    Ok(())
}
