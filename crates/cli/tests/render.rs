//! `jumpctl render` end to end on a committed trajectory and on a small synthetic eval trace.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn jumpctl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_jumpctl"))
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// (width, height, RGB pixels) of a PNG file.
fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(std::fs::File::open(path).unwrap())
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// (width, height, frame count, delays in 1/100 s) of a GIF file.
fn read_gif(path: &Path) -> (u16, u16, usize, Vec<u16>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let (w, h) = (dec.width(), dec.height());
    let mut delays = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height), (w, h));
        delays.push(f.delay);
    }
    (w, h, delays.len(), delays)
}

fn non_white(rgb: &[u8]) -> usize {
    rgb.chunks_exact(3)
        .filter(|p| *p != [255, 255, 255])
        .count()
}

#[test]
fn render_a_committed_trajectory_writes_a_strip_and_a_gif_of_the_right_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pics");
    let traj = repo().join("assets/trajectories/jump_x0.60_z0.20.json");
    let st = jumpctl()
        .arg("render")
        .arg("--trajectory")
        .arg(&traj)
        .arg("--out")
        .arg(&out)
        .args(["--frames", "5", "--width", "160", "--height", "120"])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let stdout = String::from_utf8_lossy(&st.stdout);
    assert!(
        stdout.contains("strip.png") && stdout.contains("jump.gif"),
        "{stdout}"
    );

    let (w, h, rgb) = read_png(&out.join("strip.png"));
    assert_eq!((w, h), (5 * 160, 120));
    // every panel has a robot (and floor) drawn in it
    for k in 0..5 {
        let panel: Vec<u8> = (0..120)
            .flat_map(|row| {
                let start = 3 * (row * 800 + k * 160);
                rgb[start..start + 3 * 160].to_vec()
            })
            .collect();
        assert!(non_white(&panel) > 160 * 120 / 10, "panel {k} nearly empty");
    }

    // 1.2 s of 1 ms samples at 25 fps: every 40th tick, 0..=1200 -> 31 frames of 4/100 s
    let (gw, gh, n, delays) = read_gif(&out.join("jump.gif"));
    assert_eq!((gw, gh), (160, 120));
    assert_eq!(n, 31);
    assert!(delays.iter().all(|d| *d == 4), "{delays:?}");
}

/// A trace with the columns the renderer reads (the real one has more, see
/// docs/trace-format.md): the robot standing and sliding 0.1 m forward over 100 ticks.
fn write_trace(dir: &Path) -> PathBuf {
    let joints = ["FR", "FL", "RR", "RL"]
        .iter()
        .flat_map(|l| ["hip", "thigh", "calf"].map(|j| format!("q_{l}_{j}_rad")))
        .collect::<Vec<_>>();
    let mut csv = format!(
        "t_s,phase,base_x_m,base_y_m,base_z_m,base_qw,base_qx,base_qy,base_qz,{}\n",
        joints.join(",")
    );
    for k in 0..=100 {
        let q = [0.0, 0.9, -1.8].repeat(4);
        let q: Vec<String> = q.iter().map(|v| v.to_string()).collect();
        csv.push_str(&format!(
            "{},contact,{},0,0.27,1,0,0,0,{}\n",
            0.001 * (k + 1) as f64,
            0.001 * k as f64,
            q.join(",")
        ));
    }
    let path = dir.join("episode_0.csv");
    std::fs::write(&path, csv).unwrap();
    std::fs::write(
        dir.join("episode_0.json"),
        r#"{"schema_version": 1, "seed": 3,
            "blocks": [{"center_xy_m": [0.2, -0.13], "half_size_xy_m": [0.05, 0.05], "height_m": 0.06}],
            "platform": null}"#,
    )
    .unwrap();
    path
}

#[test]
fn render_a_trace_uses_its_ticks_and_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let trace = write_trace(dir.path());
    let out = dir.path().join("pics");
    let st = jumpctl()
        .arg("render")
        .arg("--trace")
        .arg(&trace)
        .arg("--out")
        .arg(&out)
        .args([
            "--frames", "3", "--fps", "50", "--width", "100", "--height", "80",
        ])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let stdout = String::from_utf8_lossy(&st.stdout);
    // the snapshots are ticks 0, 50 and 100, at the trace's own times
    assert!(stdout.contains("t = 0.001, 0.051, 0.101 s"), "{stdout}");
    let (w, h, rgb) = read_png(&out.join("strip.png"));
    assert_eq!((w, h), (300, 80));
    // the block's colour (jump-render's default obstacle colour) is in the picture
    assert!(rgb.chunks_exact(3).any(|p| p == [170, 160, 150]));
    // 101 ticks of 1 ms at 50 fps: every 20th, 0..=100 -> 6 frames of 2/100 s
    let (gw, gh, n, delays) = read_gif(&out.join("jump.gif"));
    assert_eq!((gw, gh, n), (100, 80, 6));
    assert!(delays.iter().all(|d| *d == 2));
}

#[test]
fn render_errors_name_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let trace = write_trace(dir.path());
    std::fs::remove_file(dir.path().join("episode_0.json")).unwrap();
    let st = jumpctl()
        .arg("render")
        .arg("--trace")
        .arg(&trace)
        .arg("--out")
        .arg(dir.path().join("x"))
        .output()
        .unwrap();
    assert!(!st.status.success());
    assert!(String::from_utf8_lossy(&st.stderr).contains("sidecar"));

    let traj = repo().join("assets/trajectories/jump_x0.60_z0.00.json");
    let st = jumpctl()
        .arg("render")
        .arg("--trajectory")
        .arg(&traj)
        .arg("--out")
        .arg(dir.path().join("y"))
        .args(["--width", "0"])
        .output()
        .unwrap();
    assert!(!st.status.success());
    assert!(
        String::from_utf8_lossy(&st.stderr).contains("size"),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );

    let st = jumpctl()
        .arg("render")
        .arg("--out")
        .arg(dir.path().join("z"))
        .output()
        .unwrap();
    assert!(!st.status.success(), "a source is required");
}
