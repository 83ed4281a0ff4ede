//! `jumpctl plot` and `jumpctl report` on small synthetic run folders and traces (no simulator
//! needed): the figures decode at the requested size and show the data; bad input fails with a
//! message naming the file and the row.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn jumpctl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jumpctl"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "failed: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn fails(out: &Output) -> String {
    assert!(!out.status.success(), "unexpected success");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A run folder with `n` episodes of 40 steps whose return is `f(episode)`, and an eval.csv
/// every 10 episodes.
fn run_folder(root: &Path, name: &str, n: usize, f: impl Fn(usize) -> f64) -> PathBuf {
    let dir = root.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let mut ep = String::from("env_steps,episode,return,length,terminated\n");
    let mut ev = String::from("env_steps,episodes,mean_return,std_return,min_return,max_return\n");
    for e in 0..n {
        writeln!(ep, "{},{e},{},40,1", 40 * (e + 1), f(e)).unwrap();
        if (e + 1) % 10 == 0 {
            writeln!(ev, "{},5,{},1,0,2", 40 * (e + 1), f(e)).unwrap();
        }
    }
    std::fs::write(dir.join("episodes.csv"), ep).unwrap();
    std::fs::write(dir.join("eval.csv"), ev).unwrap();
    dir
}

fn summary(root: &Path, name: &str, reward: f64) -> PathBuf {
    let dir = root.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let s = format!(
        r#"{{"episodes": 100, "reward": {{"mean": {reward}, "std": 4.0}}, "landed_rate": 0.25,
        "post_hold_score": {{"mean": 50.0, "std": 30.0}}, "flips": 3,
        "landing_error_m": {{"mean": 0.12, "std": 0.05}}, "peak_voltage_v": {{"mean": 21.0, "std": 0.3}},
        "max_peak_voltage_v": 21.5, "peak_power_w": {{"mean": 1250.0, "std": 20.0}},
        "max_peak_power_w": 1290.0, "unstable": 0}}"#
    );
    std::fs::write(dir.join("summary.json"), s).unwrap();
    dir
}

fn trace_header() -> Vec<String> {
    let legs = ["FR", "FL", "RR", "RL"];
    let joints: Vec<String> = legs
        .iter()
        .flat_map(|l| ["hip", "thigh", "calf"].map(|j| format!("{l}_{j}")))
        .collect();
    let mut h: Vec<String> = [
        "t_s",
        "phase",
        "base_x_m",
        "base_y_m",
        "base_z_m",
        "base_qw",
        "base_qx",
        "base_qy",
        "base_qz",
        "base_roll_rad",
        "base_pitch_rad",
        "base_yaw_rad",
    ]
    .map(String::from)
    .to_vec();
    for (p, u) in [
        ("q", "rad"),
        ("qdot", "rad_s"),
        ("tau_req", "nm"),
        ("tau_cmd", "nm"),
        ("tau_app", "nm"),
        ("volt", "v"),
    ] {
        h.extend(joints.iter().map(|j| format!("{p}_{j}_{u}")));
    }
    h.push("power_cmd_w".into());
    h.push("power_app_w".into());
    h.extend(legs.map(|l| format!("contact_{l}")));
    for l in legs {
        h.extend(["x", "y", "z"].map(|a| format!("offset_{l}_{a}_m")));
    }
    h
}

/// A trace in docs/trace-format.md's layout: 1.2 s at 1 kHz, front feet off at 0.52 s,
/// flight at 0.84 s, landing at 1.0 s; voltage and power peaks scale with `scale`.
fn trace(dir: &Path, k: usize, mode: &str, scale: f64) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let h = trace_header();
    let mut csv = h.join(",");
    csv.push('\n');
    for i in 1..=1200 {
        let t = i as f64 / 1000.0;
        let phase = if t < 0.84 {
            "contact"
        } else if t < 1.0 {
            "flight"
        } else {
            "landing"
        };
        let w = (std::f64::consts::PI * t.min(0.84) / 0.84).sin();
        let row: Vec<String> = h
            .iter()
            .map(|c| {
                let v = match c.as_str() {
                    "t_s" => return t.to_string(),
                    "phase" => return phase.to_owned(),
                    "power_cmd_w" | "power_app_w" => 3000.0 * scale * w * w,
                    "contact_FR" | "contact_FL" => f64::from(u8::from(t < 0.52)),
                    "contact_RR" | "contact_RL" => f64::from(u8::from(!(0.84..1.0).contains(&t))),
                    c if c.starts_with("volt_") => 25.0 * scale * w,
                    c if c.starts_with("tau_") => 30.0 * scale * w,
                    _ => 0.0,
                };
                v.to_string()
            })
            .collect();
        csv.push_str(&row.join(","));
        csv.push('\n');
    }
    let path = dir.join(format!("episode_{k}.csv"));
    std::fs::write(&path, csv).unwrap();
    let meta = format!(
        r#"{{"schema_version": 1, "reference": "jump_x0.60_z0.20", "seed": {k}, "policy": "feedforward",
        "noise": {{"block_heights_m": [0.06, 0.06, 0, 0], "mass_scale": 1, "inertia_scale": 1}},
        "blocks": [], "platform": null, "goal": {{"x_m": 0.6, "z_m": 0.2, "pitch_rad": 0}},
        "flight_start_s": 0.84, "landing_start_s": 1.0,
        "limits": {{"mode": "{mode}", "plant_mode": "voltage-and-power", "torque_limit_nm": 33.5,
                    "battery_voltage_v": 21.5, "battery_power_w": 1290.0}}, "report": null}}"#
    );
    std::fs::write(path.with_extension("json"), meta).unwrap();
    path
}

/// Decodes a PNG: (width, height, RGB pixels).
fn decode_png(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let bytes = &buf[..info.buffer_size()];
    let step = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("unexpected colour type {other:?}"),
    };
    let px = bytes.chunks(step).map(|c| [c[0], c[1], c[2]]).collect();
    (info.width, info.height, px)
}

fn count(px: &[[u8; 3]], rgb: [u8; 3]) -> usize {
    px.iter().filter(|p| **p == rgb).count()
}

const BLUE: [u8; 3] = [31, 119, 180];
const RED: [u8; 3] = [214, 39, 40];
const GREEN: [u8; 3] = [44, 160, 44];

/// A minimal XML well-formedness check: every element closes in order, one root `<svg>`.
fn check_xml(text: &str) {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = text;
    let mut roots = 0;
    while let Some(i) = rest.find('<') {
        rest = &rest[i + 1..];
        let j = rest.find('>').expect("unclosed tag");
        let tag = &rest[..j];
        rest = &rest[j + 1..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(
                stack.pop().as_deref(),
                Some(name.trim()),
                "mismatched </{name}>"
            );
        } else {
            let name = tag.split_whitespace().next().unwrap().trim_end_matches('/');
            if stack.is_empty() {
                roots += 1;
            }
            if !tag.ends_with('/') {
                stack.push(name.to_owned());
            }
        }
    }
    assert!(stack.is_empty(), "unclosed elements {stack:?}");
    assert_eq!(roots, 1);
}

#[test]
fn training_png_has_the_size_the_groups_and_the_dotted_baselines() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path();
    // Two groups of three seeds of different lengths (60, 80, 100 episodes).
    let high: Vec<String> = (0..3)
        .map(|k| {
            let d = run_folder(r, &format!("high{k}"), 60 + 20 * k, |e| {
                50.0 + e as f64 * 0.4 + k as f64
            });
            s(&d).to_owned()
        })
        .collect();
    let low: Vec<String> = (0..3)
        .map(|k| {
            let d = run_folder(r, &format!("low{k}"), 60 + 20 * k, |e| {
                10.0 + e as f64 * 0.8 - k as f64
            });
            s(&d).to_owned()
        })
        .collect();
    let bh = summary(r, "ff-high", 40.0);
    let bl = summary(r, "ff-low", 5.0);
    let out = r.join("fig/training.png");
    let stdout = ok(&jumpctl(&[
        "plot",
        "training",
        "--group",
        &format!("high={}", high.join(",")),
        "--group",
        &format!("low={}", low.join(",")),
        "--baseline",
        &format!("high={}", s(&bh)),
        "--baseline",
        &format!("low={}", s(&bl)),
        "--window",
        "10",
        "--width",
        "640",
        "--height",
        "400",
        "--out",
        s(&out),
    ]));
    // Cut to the shortest run: 60 episodes of 40 steps.
    assert!(
        stdout.contains("high: 3 run(s), common range 40..2400 steps"),
        "{stdout}"
    );
    // The rolling mean (10 episodes) at episode 59 of seed k is 50 + 0.4 * 54.5 + k; mean over
    // k = 0, 1, 2 is 72.8.
    assert!(stdout.contains("mean at the end 72.8"), "{stdout}");
    assert!(
        stdout.contains("baseline high: mean reward 40.00"),
        "{stdout}"
    );
    let (w, h, px) = decode_png(&out);
    assert_eq!((w, h), (640, 400));
    // Both groups' mean lines and bands are drawn in their colours; the band is lighter.
    assert!(count(&px, BLUE) > 300, "blue pixels {}", count(&px, BLUE));
    assert!(count(&px, RED) > 300, "red pixels {}", count(&px, RED));
    let white = count(&px, [255, 255, 255]);
    assert!(
        white > px.len() / 2 && white < px.len(),
        "white pixels {white}"
    );
    // The command is written beside the figure, and re-running it reproduces the same file.
    let cmd = std::fs::read_to_string(r.join("fig/training.png.cmd")).unwrap();
    assert!(cmd.starts_with("jumpctl plot training --group "), "{cmd}");
    let before = std::fs::read(&out).unwrap();
    std::fs::remove_file(&out).unwrap();
    let st = Command::new("sh")
        .arg("-c")
        .arg(cmd.replacen("jumpctl", env!("CARGO_BIN_EXE_jumpctl"), 1))
        .output()
        .unwrap();
    ok(&st);
    assert_eq!(std::fs::read(&out).unwrap(), before);
}

#[test]
fn training_svg_is_xml_with_the_legend() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path();
    let a = run_folder(r, "a", 30, |e| e as f64);
    let b = run_folder(r, "b", 30, |e| 2.0 * e as f64);
    let base = summary(r, "ff", 12.5);
    let out = r.join("t.svg");
    let stdout = ok(&jumpctl(&[
        "plot",
        "training",
        "--run",
        s(&a),
        s(&b),
        "--label",
        "learned high",
        "--baseline",
        s(&base),
        "--metric",
        "eval",
        "--spread",
        "std",
        "--out",
        s(&out),
    ]));
    // eval.csv rows at 400, 800, 1200 steps: last values 29 and 58, mean 43.5.
    assert!(stdout.contains("common range 400..1200"), "{stdout}");
    assert!(stdout.contains("mean at the end 43.5"), "{stdout}");
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..80]);
    check_xml(&svg);
    assert!(svg.contains("learned high (2 seeds)"));
    assert!(svg.contains("feed-forward baseline: 12.5"));
    assert!(svg.contains("deterministic evaluation, mean return"));
}

#[test]
fn trace_figures_overlay_the_cases_with_limits_and_phases() {
    let dir = tempfile::tempdir().unwrap();
    let t = dir.path().join("traces");
    let a = trace(&t, 0, "saturate", 1.25);
    let b = trace(&t, 1, "voltage", 1.0);
    let c = trace(&t, 2, "voltage-and-power", 0.5);
    let out = dir.path().join("fig7.png");
    let stdout = ok(&jumpctl(&[
        "plot",
        "trace",
        "--trace",
        s(&a),
        s(&b),
        s(&c),
        "--out",
        s(&out),
    ]));
    // Peaks as written: 25 V * 1.25, 3000 W * 1.25; phases from the contacts and the sidecar.
    assert!(
        stdout.contains("peak |V| thigh 31.2 calf 31.2 (battery 21.5 V)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("peak power 3750 W (battery 1290 W)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("rear-only contact 0.520 s, flight 0.840 s, landing 1.000 s"),
        "{stdout}"
    );
    let (w, h, px) = decode_png(&out);
    assert_eq!((w, h), (900, 1250));
    for (name, c) in [("blue", BLUE), ("red", RED), ("green", GREEN)] {
        assert!(count(&px, c) > 500, "{name} pixels {}", count(&px, c));
    }
    // The power panel alone, as SVG, with the default legend text from the sidecars.
    let out = dir.path().join("power.svg");
    ok(&jumpctl(&[
        "plot",
        "trace",
        "--trace",
        s(&c),
        "--panels",
        "power",
        "--out",
        s(&out),
    ]));
    let svg = std::fs::read_to_string(&out).unwrap();
    check_xml(&svg);
    assert!(svg.contains("voltage-and-power, plant voltage-and-power, jump_x0.60_z0.20"));
    assert!(svg.contains("total power demand"));
    assert!(svg.contains("width=\"900\" height=\"400\""));
}

#[test]
fn bad_input_names_the_file_and_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path();
    let out = r.join("x.png");
    // NaN in a return: line 5 of episodes.csv (header is line 1).
    let bad = run_folder(r, "nan", 10, |e| if e == 3 { f64::NAN } else { 1.0 });
    let err = fails(&jumpctl(&[
        "plot",
        "training",
        "--run",
        s(&bad),
        "--out",
        s(&out),
    ]));
    assert!(
        err.contains("nan/episodes.csv: line 5, column `return`: NaN"),
        "{err}"
    );
    // An empty run (header only).
    let empty = run_folder(r, "empty", 0, |_| 0.0);
    let err = fails(&jumpctl(&[
        "plot",
        "training",
        "--run",
        s(&empty),
        "--out",
        s(&out),
    ]));
    assert!(err.contains("empty/episodes.csv: no episodes"), "{err}");
    let err = fails(&jumpctl(&[
        "plot",
        "training",
        "--run",
        s(&empty),
        "--metric",
        "eval",
        "--out",
        s(&out),
    ]));
    assert!(err.contains("empty/eval.csv: no evaluation rows"), "{err}");
    // A missing folder, a short row, a bad extension.
    let err = fails(&jumpctl(&[
        "plot",
        "training",
        "--run",
        "no/such/run",
        "--out",
        s(&out),
    ]));
    assert!(err.contains("no/such/run: not a run folder"), "{err}");
    let short = run_folder(r, "short", 5, |_| 1.0);
    let text = std::fs::read_to_string(short.join("episodes.csv")).unwrap();
    std::fs::write(short.join("episodes.csv"), format!("{text}240,5\n")).unwrap();
    let err = fails(&jumpctl(&[
        "plot",
        "training",
        "--run",
        s(&short),
        "--out",
        s(&out),
    ]));
    assert!(
        err.contains("short/episodes.csv: line 7: 2 fields, the header has 5"),
        "{err}"
    );
    let good = run_folder(r, "good", 5, |_| 1.0);
    let err = fails(&jumpctl(&[
        "plot",
        "training",
        "--run",
        s(&good),
        "--out",
        s(&r.join("x.pdf")),
    ]));
    assert!(err.contains("x.pdf: unknown figure format"), "{err}");
    assert!(!r.join("x.pdf").exists());
    // A trace without the voltage column of the RR thigh, and one without its sidecar.
    let t = trace(&r.join("tr"), 0, "voltage", 1.0);
    let text = std::fs::read_to_string(&t).unwrap();
    std::fs::write(&t, text.replacen("volt_RR_thigh_v", "volt_RR_thigh_x", 1)).unwrap();
    let err = fails(&jumpctl(&[
        "plot",
        "trace",
        "--trace",
        s(&t),
        "--out",
        s(&out),
    ]));
    assert!(
        err.contains("episode_0.csv: missing column `volt_RR_thigh_v`"),
        "{err}"
    );
    let t1 = trace(&r.join("tr"), 1, "voltage", 1.0);
    let mut lines: Vec<String> = std::fs::read_to_string(&t1)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    let col = trace_header()
        .iter()
        .position(|c| c == "power_cmd_w")
        .unwrap();
    let mut cells: Vec<String> = lines[10].split(',').map(String::from).collect();
    cells[col] = "NaN".into();
    lines[10] = cells.join(",");
    std::fs::write(&t1, lines.join("\n")).unwrap();
    let err = fails(&jumpctl(&[
        "plot",
        "trace",
        "--trace",
        s(&t1),
        "--out",
        s(&out),
    ]));
    assert!(
        err.contains("episode_1.csv: line 11, column `power_cmd_w`: NaN"),
        "{err}"
    );
    std::fs::remove_file(t1.with_extension("json")).unwrap();
    let err = fails(&jumpctl(&[
        "plot",
        "trace",
        "--trace",
        s(&t1),
        "--out",
        s(&out),
    ]));
    assert!(err.contains("episode_1.json (the sidecar of"), "{err}");
    assert!(!out.exists(), "no figure is written on bad input");
}

#[test]
fn report_gathers_the_table_and_figures_with_their_commands() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path();
    let run = run_folder(r, "run", 40, |e| e as f64);
    let ff = summary(r, "ff", 7.0);
    let fig = r.join("work/curve.png");
    ok(&jumpctl(&[
        "plot",
        "training",
        "--run",
        s(&run),
        "--out",
        s(&fig),
    ]));
    let page = r.join("results/README.md");
    ok(&jumpctl(&[
        "report",
        "--eval",
        &format!("feed-forward@blocks-10cm={}", s(&ff)),
        "--train",
        s(&run),
        "--figure",
        &format!("{}=Training curve", s(&fig)),
        "--out",
        s(&page),
        "--command",
        "jumpctl eval --noise blocks-10cm --out ff",
    ]));
    let md = std::fs::read_to_string(&page).unwrap();
    assert!(md.contains("| feed-forward | blocks-10cm | 100 | 7.0 ± 4.0 | 50.0 ± 30.0 | 25 % | 3 | 0.120 ± 0.050 | 21.0, 21.5 | 1250, 1290 | 0 |"), "{md}");
    // 40 episodes, returns 0..39: the mean of the last 20 is 29.5.
    assert!(
        md.contains("| 1600 | 40 | 29.5 | 39.0 ± 1.0 at 1600 steps |"),
        "{md}"
    );
    assert!(md.contains("![Training curve](curve.png)"), "{md}");
    assert!(md.contains("jumpctl plot training --run "), "{md}");
    assert!(
        md.contains("jumpctl eval --noise blocks-10cm --out ff"),
        "{md}"
    );
    assert!(md.contains("jumpctl report --eval "), "{md}");
    // The figure was copied next to the page, with its command.
    assert_eq!(
        std::fs::read(r.join("results/curve.png")).unwrap(),
        std::fs::read(&fig).unwrap()
    );
    assert!(r.join("results/curve.png.cmd").exists());
    // A figure without its command is refused.
    std::fs::remove_file(r.join("work/curve.png.cmd")).unwrap();
    let err = fails(&jumpctl(&[
        "report",
        "--figure",
        s(&fig),
        "--out",
        s(&page),
    ]));
    assert!(err.contains("curve.png.cmd"), "{err}");
}
