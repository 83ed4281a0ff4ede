//! Prints the A1's feet, foot Jacobians, standing height and planar parameters in the home pose.
//!
//! Run: `cargo run -p a1-model --example fk_a1`
#![allow(clippy::print_stdout)]

use a1_model::{Leg, Robot};

fn main() -> Result<(), a1_model::Error> {
    let robot = Robot::a1();
    let q = robot.home_pose();
    println!(
        "{}: {:.3} kg, foot radius {} m, home pose {:?} rad per leg",
        robot.name(),
        robot.total_mass_kg(),
        robot.foot_radius_m(),
        Leg::FrontRight.of(&q)
    );
    for leg in Leg::ALL {
        let q_leg = leg.of(&q);
        let (p, jac) = robot.foot_position_and_jacobian(leg, &q_leg);
        let back = robot.leg_ik(leg, &p)?;
        println!(
            "{} foot (trunk frame) = [{:+.5}, {:+.5}, {:+.5}] m; IK -> {:?}",
            leg.prefix(),
            p.x,
            p.y,
            p.z,
            back.map(|a| (a * 1e9).round() / 1e9)
        );
        println!("  Jacobian (m/rad):{jac:.5}");
    }
    println!(
        "nominal standing height: {:.5} m",
        robot.nominal_standing_height_m()
    );
    println!("planar model: {:#?}", robot.planar_params());
    Ok(())
}
