//! A model overlay (model-gap's) turned into jump-env settings: what is applied, what is
//! reported as not representable.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use jump_env::{EnvOverlayOptions, EnvSettings, Error};
use model_gap::{Effects, Overlay};
use motor_limits::LimitMode;
use sim_mujoco::SceneSettings;

fn overlay(spec: &str) -> Overlay {
    Overlay::new(
        "a1",
        &SceneSettings::default(),
        &Effects::parse(spec).unwrap(),
        "test",
    )
}

#[test]
fn scene_effects_go_into_the_env_scene_and_keep_its_own_settings() {
    let mut base = EnvSettings::default();
    base.scene.trunk_mass_scale = 1.1;
    let o = overlay(
        "joint-friction=0.9,armature=0.01,payload=1.5,foot-friction=0.4,ground-softness=0.05,joint-damping=0.3",
    );
    let env = base.with_overlay(&o, EnvOverlayOptions::default()).unwrap();
    assert!(env.unsupported.is_empty(), "{:?}", env.unsupported);
    assert_eq!(env.applied.len(), 6);
    let s = &env.settings.scene;
    assert_eq!(s.joint_friction_nm, Some(0.9));
    assert_eq!(s.joint_damping_nm_s_per_rad, Some(0.3));
    assert_eq!(s.joint_armature_kg_m2, 0.01);
    assert_eq!(s.payload.as_ref().unwrap().mass_kg, 1.5);
    assert_eq!(s.foot_friction, 0.4);
    assert_eq!(s.ground_solref[0], 0.05);
    assert_eq!(s.trunk_mass_scale, 1.1, "the env's own scene settings stay");
    assert_eq!(env.settings.controller, base.controller);
    env.settings.validate().unwrap();
    jump_env::JumpEnv::new(
        env.settings.clone(),
        vec![jump_env::JumpReference::hold(
            &a1_model::Robot::a1(),
            a1_model::Robot::a1().home_pose(),
            0.1,
        )],
    )
    .unwrap();
}

#[test]
fn actuator_effects_go_to_the_plant_and_limits_can_go_into_the_controller() {
    let o = overlay("actuation-delay=0.005,motor-strength=0.9,voltage-limit=18");
    let base = EnvSettings::default();
    let env = base.with_overlay(&o, EnvOverlayOptions::default()).unwrap();
    assert!(env.unsupported.is_empty(), "{:?}", env.unsupported);
    let a = &env.settings.plant_actuation;
    assert_eq!((a.delay_s, a.strength), (0.005, 0.9));
    assert_eq!(
        a.motor.unwrap().battery_voltage_v,
        18.0,
        "the plant's battery"
    );
    assert_eq!(
        env.settings.controller, base.controller,
        "the controller believes the nominal"
    );
    assert_eq!(env.settings.plant_limits, Some(LimitMode::Voltage));
    env.settings.validate().unwrap();
    assert!(env.clone().require_complete().is_ok());

    let with = base
        .with_overlay(
            &o,
            EnvOverlayOptions {
                limits_into_controller: true,
            },
        )
        .unwrap();
    assert_eq!(with.settings.controller.motor.battery_voltage_v, 18.0);
    assert_eq!(with.settings.plant_actuation.motor, None);
    assert_eq!(with.settings.plant_limits, Some(LimitMode::Voltage));
    assert!(with.unsupported.is_empty());

    let test_only = base
        .with_overlay(
            &overlay("fr-calf-torque-offset=1.0"),
            EnvOverlayOptions::default(),
        )
        .unwrap();
    assert_eq!(test_only.unsupported.len(), 1);
    let err = test_only.require_complete().unwrap_err();
    assert!(matches!(err, Error::UnsupportedByEnv { .. }));

    let p = base
        .with_overlay(
            &overlay("power-limit=1000"),
            EnvOverlayOptions {
                limits_into_controller: true,
            },
        )
        .unwrap();
    assert_eq!(p.settings.controller.motor.battery_power_w, 1000.0);
    assert_eq!(p.settings.plant_limits, Some(LimitMode::VoltageAndPower));
    assert!(p.require_complete().is_ok());
}
