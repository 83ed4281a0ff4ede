#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Public API of jump-render: sizes, placement, files that decode back, bad input.

use a1_model::{Leg, Robot};
use jump_render::{
    Colour, Error, Frame, Framing, Obstacle, RgbImage, Skeleton, View, encode_gif, render_sequence,
    render_side_view, snapshot_strip, strip_indices, window_for, write_gif,
};

fn stand(robot: &Robot) -> Frame {
    Frame::from_planar(
        0.0,
        robot.nominal_standing_height_m(),
        0.0,
        robot.home_pose(),
    )
}

fn fixed_view(m_per_px: f64) -> View {
    View {
        width_px: 500,
        height_px: 300,
        framing: Framing::Fixed {
            x_min_m: -0.4,
            z_min_m: -0.1,
            m_per_px,
        },
        ..View::default()
    }
}

/// Pixels that are neither sky nor floor: the robot (and obstacles, if any).
fn drawn_pixels(img: &RgbImage, view: &View) -> Vec<(u32, u32)> {
    let skip: [Colour; 3] = [
        view.colours.background,
        view.colours.ground,
        view.colours.ground_line,
    ];
    let mut out = Vec::new();
    for row in 0..img.height {
        for col in 0..img.width {
            if !skip.contains(&img.pixel(col, row).unwrap()) {
                out.push((col, row));
            }
        }
    }
    out
}

#[test]
fn image_has_the_asked_size_and_is_not_empty() {
    let robot = Robot::a1();
    for (w, h) in [(480, 320), (123, 77), (64, 400)] {
        let view = View {
            width_px: w,
            height_px: h,
            ..View::default()
        };
        let img = render_side_view(&robot, &stand(&robot), &[], &view).unwrap();
        assert_eq!((img.width, img.height), (w, h));
        assert_eq!(img.data.len(), (w * h * 3) as usize);
        let robot_px = drawn_pixels(&img, &view).len();
        // auto framing: the robot fills a good part of the picture
        assert!(
            robot_px as f64 > 0.02 * f64::from(w * h),
            "{w}x{h}: only {robot_px} robot pixels"
        );
    }
}

#[test]
fn shifting_the_base_by_0_2_m_moves_the_drawing_by_0_2_m_over_the_scale() {
    let robot = Robot::a1();
    let m_per_px = 0.002; // 0.2 m = 100 px
    let view = fixed_view(m_per_px);
    let f0 = stand(&robot);
    let a = render_side_view(&robot, &f0, &[], &view).unwrap();
    let b = render_side_view(&robot, &f0.shifted_x(0.2), &[], &view).unwrap();
    let (pa, pb) = (drawn_pixels(&a, &view), drawn_pixels(&b, &view));
    assert!(pa.len() > 1000, "{}", pa.len());
    // same shape, moved: same pixel count (up to anti-aliasing), bounding boxes 100 px apart
    assert!((pa.len() as f64 - pb.len() as f64).abs() < 0.02 * pa.len() as f64);
    let bbox = |p: &[(u32, u32)]| {
        let c0 = p.iter().map(|q| q.0).min().unwrap();
        let c1 = p.iter().map(|q| q.0).max().unwrap();
        let r0 = p.iter().map(|q| q.1).min().unwrap();
        let r1 = p.iter().map(|q| q.1).max().unwrap();
        (c0, c1, r0, r1)
    };
    let (ba, bb) = (bbox(&pa), bbox(&pb));
    let expected = (0.2 / m_per_px).round() as i64;
    assert!(
        (i64::from(bb.0) - i64::from(ba.0) - expected).abs() <= 1,
        "{ba:?} {bb:?}"
    );
    assert!(
        (i64::from(bb.1) - i64::from(ba.1) - expected).abs() <= 1,
        "{ba:?} {bb:?}"
    );
    assert_eq!((ba.2, ba.3), (bb.2, bb.3));
    let mean_col =
        |p: &[(u32, u32)]| p.iter().map(|q| f64::from(q.0)).sum::<f64>() / p.len() as f64;
    let shift = mean_col(&pb) - mean_col(&pa);
    assert!(
        (shift - 0.2 / m_per_px).abs() < 0.5,
        "centroid moved {shift} px"
    );
}

#[test]
fn trunk_is_drawn_at_its_projected_pixel_and_feet_on_the_floor() {
    let robot = Robot::a1();
    let view = fixed_view(0.002);
    let f = stand(&robot);
    let img = render_side_view(&robot, &f, &[], &view).unwrap();
    let win = window_for(&robot, &[f], &[], &view).unwrap();
    let (c, r) = win.to_px(0.0, f.base_pos_world_m[2]);
    // (0 + 0.4) / 0.002 = 200; 300 - (z + 0.1) / 0.002
    assert!((c - 200.0).abs() < 1e-9);
    assert_eq!(img.pixel(c as u32, r as u32), Some(view.colours.trunk));
    // the standing robot's near feet touch the floor: the foot colour just above z = 0 below
    // the right feet
    let sk = Skeleton::new(&robot, &f, view.trunk_box_m).unwrap();
    for leg in [Leg::FrontRight, Leg::RearRight] {
        let foot = sk.legs[leg.index()].foot_m;
        assert!(
            (foot.z - robot.foot_radius_m()).abs() < 0.01,
            "{leg:?} foot z {}",
            foot.z
        );
        let (fc, fr) = win.to_px(foot.x, foot.z);
        assert_eq!(img.pixel(fc as u32, fr as u32), Some(view.colours.foot));
    }
}

#[test]
fn skeleton_feet_agree_with_a1_model_and_the_knee_is_a_thigh_length_away() {
    let robot = Robot::a1();
    let mut f = Frame::from_planar(0.3, 0.25, 0.2, robot.home_pose());
    f.q_rad[0] = 0.1; // FR hip abducted
    f.q_rad[4] = 0.4;
    let sk = Skeleton::new(&robot, &f, View::default().trunk_box_m).unwrap();
    let (base, rot) = f.checked(0).unwrap();
    for leg in Leg::ALL {
        let expected = base + rot * robot.foot_position(leg, &leg.of(&f.q_rad));
        let l = sk.legs[leg.index()];
        assert!((l.foot_m - expected).norm() < 1e-12);
        let g = robot.leg_geometry(leg);
        assert!(((l.knee_m - l.thigh_m).norm() - g.calf_origin_m.norm()).abs() < 1e-12);
        assert!(((l.foot_m - l.knee_m).norm() - g.foot_centre_m.norm()).abs() < 1e-12);
    }
}

#[test]
fn far_side_legs_are_lighter_than_near_side_legs() {
    let robot = Robot::a1();
    let view = fixed_view(0.002);
    // hips abducted outward so the left and right feet project apart from each other is not
    // possible in a side view; instead put only the left legs forward of the right ones
    let mut q = robot.home_pose();
    for leg in [Leg::FrontLeft, Leg::RearLeft] {
        q[leg.index() * 3 + 1] = 0.3; // thigh swung forward
    }
    let f = Frame::from_planar(0.0, 0.3, 0.0, q);
    let img = render_side_view(&robot, &f, &[], &view).unwrap();
    let win = window_for(&robot, &[f], &[], &view).unwrap();
    let sk = Skeleton::new(&robot, &f, view.trunk_box_m).unwrap();
    let brightness = |leg: Leg| {
        let p = sk.legs[leg.index()].foot_m;
        let (c, r) = win.to_px(p.x, p.z);
        img.pixel(c as u32, r as u32)
            .unwrap()
            .iter()
            .map(|v| u32::from(*v))
            .sum::<u32>()
    };
    let (near, far) = (brightness(Leg::FrontRight), brightness(Leg::FrontLeft));
    let foot: u32 = view.colours.foot.iter().map(|v| u32::from(*v)).sum();
    assert_eq!(near, foot);
    assert!(far > near + 150, "near {near}, far {far}");
}

#[test]
fn obstacles_are_drawn_from_the_floor_to_their_height() {
    let robot = Robot::a1();
    let view = fixed_view(0.002);
    let block = Obstacle::block(0.35, 0.05, 0.1);
    let img = render_side_view(&robot, &stand(&robot), &[block], &view).unwrap();
    let win = window_for(&robot, &[stand(&robot)], &[block], &view).unwrap();
    let (c, r_mid) = win.to_px(0.35, 0.05);
    assert_eq!(
        img.pixel(c as u32, r_mid as u32),
        Some(view.colours.obstacle)
    );
    let (_, r_above) = win.to_px(0.35, 0.12);
    assert_eq!(
        img.pixel(c as u32, r_above as u32),
        Some(view.colours.background)
    );
}

fn walk(robot: &Robot, n: usize) -> Vec<Frame> {
    (0..n)
        .map(|k| stand(robot).shifted_x(0.01 * k as f64))
        .collect()
}

#[test]
fn strip_has_n_panels_of_the_view_size_and_the_robot_moves_across_them() {
    let robot = Robot::a1();
    let view = View {
        width_px: 200,
        height_px: 150,
        ..View::default()
    };
    let frames = walk(&robot, 61);
    let strip = snapshot_strip(&robot, &frames, &[], 4, &view).unwrap();
    assert_eq!((strip.width, strip.height), (800, 150));
    assert_eq!(strip_indices(61, 4).unwrap(), vec![0, 20, 40, 60]);
    // mean robot column within each panel grows (the window is fixed)
    let mut means = Vec::new();
    for k in 0..4 {
        let (mut sum, mut cnt) = (0.0, 0.0);
        for row in 0..150 {
            for col in 1..200 {
                let p = strip.pixel(k * 200 + col, row).unwrap();
                if p == view.colours.trunk {
                    sum += f64::from(col);
                    cnt += 1.0;
                }
            }
        }
        assert!(cnt > 50.0, "panel {k}: {cnt}");
        means.push(sum / cnt);
    }
    assert!(means.windows(2).all(|w| w[1] > w[0] + 5.0), "{means:?}");
}

#[test]
fn png_file_decodes_to_the_same_pixels() {
    let robot = Robot::a1();
    let view = View {
        width_px: 150,
        height_px: 100,
        ..View::default()
    };
    let strip = snapshot_strip(&robot, &walk(&robot, 10), &[], 3, &view).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sub/strip.png");
    strip.write_png(&path).unwrap();
    let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (450, 100));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(&buf[..info.buffer_size()], strip.data.as_slice());
    // no temporary file left behind
    let names: Vec<_> = std::fs::read_dir(dir.path().join("sub")).unwrap().collect();
    assert_eq!(names.len(), 1);
}

#[test]
fn gif_file_decodes_to_the_frame_count_size_and_delay() {
    let robot = Robot::a1();
    let view = View {
        width_px: 120,
        height_px: 90,
        ..View::default()
    };
    let imgs = render_sequence(&robot, &walk(&robot, 7), &[], &view).unwrap();
    assert_eq!(imgs.len(), 7);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("jump.gif");
    write_gif(&path, &imgs, 25.0).unwrap();
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(&path).unwrap()).unwrap();
    assert_eq!((dec.width(), dec.height()), (120, 90));
    let mut count = 0;
    while let Some(frame) = dec.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height), (120, 90));
        assert_eq!(frame.delay, 4);
        // quantized colours: the sky stays (nearly) white at the top-left corner
        assert!(frame.buffer[..3].iter().all(|v| *v > 240));
        count += 1;
    }
    assert_eq!(count, 7);
}

#[test]
fn bad_input_is_an_error() {
    let robot = Robot::a1();
    let view = View::default();
    let mut nan = stand(&robot);
    nan.q_rad[5] = f64::NAN;
    assert!(matches!(
        render_side_view(&robot, &nan, &[], &view),
        Err(Error::NonFinite { what }) if what.contains("q_rad")
    ));
    let mut inf = stand(&robot);
    inf.base_pos_world_m[0] = f64::INFINITY;
    assert!(matches!(
        render_side_view(&robot, &inf, &[], &view),
        Err(Error::NonFinite { .. })
    ));
    let mut zero_q = stand(&robot);
    zero_q.base_quat_wxyz = [0.0; 4];
    assert!(matches!(
        render_side_view(&robot, &zero_q, &[], &view),
        Err(Error::ZeroQuaternion { index: 0 })
    ));
    let zero = View {
        width_px: 0,
        ..View::default()
    };
    assert!(matches!(
        render_side_view(&robot, &stand(&robot), &[], &zero),
        Err(Error::ZeroSize {
            width_px: 0,
            height_px: 320
        })
    ));
    let bad_scale = fixed_view(0.0);
    assert!(matches!(
        render_side_view(&robot, &stand(&robot), &[], &bad_scale),
        Err(Error::BadViewSetting {
            field: "framing.m_per_px",
            ..
        })
    ));
    let bad_block = Obstacle {
        x_min_m: 0.5,
        x_max_m: 0.4,
        height_m: 0.1,
    };
    assert!(matches!(
        render_side_view(&robot, &stand(&robot), &[bad_block], &view),
        Err(Error::BadObstacle { index: 0, .. })
    ));
    // a NaN in a later frame names that frame
    let mut frames = walk(&robot, 5);
    frames[3].base_quat_wxyz[1] = f64::NAN;
    assert!(matches!(
        render_sequence(&robot, &frames, &[], &view),
        Err(Error::NonFinite { what }) if what.starts_with("frame 3")
    ));
    assert!(matches!(
        render_sequence(&robot, &[], &[], &view),
        Err(Error::NoFrames)
    ));
    assert!(matches!(
        snapshot_strip(&robot, &walk(&robot, 3), &[], 4, &view),
        Err(Error::StripCount {
            asked: 4,
            available: 3
        })
    ));
    assert!(matches!(
        snapshot_strip(&robot, &walk(&robot, 3), &[], 0, &view),
        Err(Error::StripCount { asked: 0, .. })
    ));
    let img = RgbImage::new(10, 10, [0, 0, 0]).unwrap();
    assert!(matches!(
        encode_gif(std::slice::from_ref(&img), 0.0),
        Err(Error::BadFrameRate { .. })
    ));
    assert!(matches!(
        encode_gif(std::slice::from_ref(&img), f64::NAN),
        Err(Error::BadFrameRate { .. })
    ));
    assert!(matches!(encode_gif(&[], 25.0), Err(Error::NoFrames)));
    let other = RgbImage::new(11, 10, [0, 0, 0]).unwrap();
    assert!(matches!(
        encode_gif(&[img.clone(), other], 25.0),
        Err(Error::FrameSizeMismatch { index: 1, .. })
    ));
    let broken = RgbImage {
        width: 10,
        height: 10,
        data: vec![0; 5],
    };
    assert!(matches!(
        broken.encode_png(),
        Err(Error::DataLength {
            expected: 300,
            got: 5,
            ..
        })
    ));
    assert!(matches!(
        RgbImage::new(0, 5, [0, 0, 0]),
        Err(Error::ZeroSize { .. })
    ));
}

#[test]
fn view_settings_parse_from_toml_with_kebab_case_framing() {
    let v: View =
        toml::from_str("width_px = 640\n[framing.follow]\nz_min_m = -0.1\nm_per_px = 0.004\n")
            .unwrap();
    assert_eq!(v.width_px, 640);
    assert_eq!(v.height_px, View::default().height_px);
    assert_eq!(
        v.framing,
        Framing::Follow {
            z_min_m: -0.1,
            m_per_px: 0.004
        }
    );
    let auto: View = toml::from_str("framing = \"auto\"").unwrap();
    assert_eq!(auto.framing, Framing::Auto);
    assert!(toml::from_str::<View>("widht_px = 3").is_err());
}
