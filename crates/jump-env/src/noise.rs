//! Per-episode environment noise: blocks of random height under the feet, and the trunk's mass
//! and inertia varied, drawn from a seeded generator (paper Section III-C "Training details").
//!
//! The default layout is the paper's experiments': one block under both front feet and one under
//! both rear feet, each of a height uniform in `[0, h]` (its snapshot captions: "the front feet
//! have a 0.05 m block beneath them, and the rear feet have a 0.01 m block"). A block under each
//! foot, independently, is the named alternative [`BlockLayout::PerFoot`].

use a1_model::NUM_LEGS;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use jump_data::NoiseSample;

use crate::error::{Error, Result};

/// The paper's noise settings by name (kebab-case in configs and on the command line).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoisePreset {
    /// `ideal`: flat ground, nominal masses.
    Ideal,
    /// `blocks-5cm`: a block of 0–5 cm under the front feet and another of 0–5 cm under the rear
    /// feet, trunk mass and inertia ±5 %.
    #[serde(rename = "blocks-5cm")]
    Blocks5cm,
    /// `blocks-10cm`: front and rear blocks of 0–10 cm each, trunk mass and inertia ±5 %.
    #[serde(rename = "blocks-10cm")]
    Blocks10cm,
    /// `blocks-5cm-per-foot`: an independent block of 0–5 cm under each foot, mass and inertia
    /// ±5 %.
    #[serde(rename = "blocks-5cm-per-foot")]
    Blocks5cmPerFoot,
    /// `blocks-10cm-per-foot`: an independent block of 0–10 cm under each foot, mass and
    /// inertia ±5 %.
    #[serde(rename = "blocks-10cm-per-foot")]
    Blocks10cmPerFoot,
    /// `front-block-6cm`: a 6 cm block under both front feet, nominal masses (the scene of the
    /// paper's sim-to-real ablation, Figs. 7-9).
    #[serde(rename = "front-block-6cm")]
    FrontBlock6cm,
}

impl NoisePreset {
    /// All presets.
    pub const ALL: [NoisePreset; 6] = [
        Self::Ideal,
        Self::Blocks5cm,
        Self::Blocks10cm,
        Self::Blocks5cmPerFoot,
        Self::Blocks10cmPerFoot,
        Self::FrontBlock6cm,
    ];

    /// The kebab-case name: the serde name, the [`std::fmt::Display`] and what [`str::parse`]
    /// takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ideal => "ideal",
            Self::Blocks5cm => "blocks-5cm",
            Self::Blocks10cm => "blocks-10cm",
            Self::Blocks5cmPerFoot => "blocks-5cm-per-foot",
            Self::Blocks10cmPerFoot => "blocks-10cm-per-foot",
            Self::FrontBlock6cm => "front-block-6cm",
        }
    }

    /// The settings this preset stands for.
    pub fn settings(self) -> NoiseSettings {
        let blocks = |h: f64, layout: BlockLayout| NoiseSettings {
            max_block_height_m: h,
            block_layout: layout,
            mass_variation: 0.05,
            inertia_variation: 0.05,
            ..NoiseSettings::default()
        };
        match self {
            Self::Ideal => NoiseSettings::default(),
            Self::Blocks5cm => blocks(0.05, BlockLayout::FrontRear),
            Self::Blocks10cm => blocks(0.10, BlockLayout::FrontRear),
            Self::Blocks5cmPerFoot => blocks(0.05, BlockLayout::PerFoot),
            Self::Blocks10cmPerFoot => blocks(0.10, BlockLayout::PerFoot),
            Self::FrontBlock6cm => NoiseSettings {
                fixed_block_heights_m: Some([0.06, 0.06, 0.0, 0.0]),
                ..NoiseSettings::default()
            },
        }
    }
}

/// How the random blocks are laid out under the feet (kebab-case).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BlockLayout {
    /// `front-rear` (default, the paper's experiments): one block under both front feet and one
    /// under both rear feet, each of an independent height uniform in `[0, h]`.
    #[default]
    FrontRear,
    /// `per-foot`: an independent block under each foot. Diagonal pairs of unequal heights then
    /// leave a stiff-legged robot on two or three feet; the env settles it compliantly.
    PerFoot,
}

impl std::fmt::Display for NoisePreset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for NoisePreset {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| Error::UnknownPreset {
                kind: "noise",
                name: s.to_owned(),
                known: Self::ALL
                    .iter()
                    .map(|p| p.name())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
}

/// Ranges of the per-episode noise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseSettings {
    /// Blocks of height uniform in `[0, max_block_height_m]` (m) under the feet, laid out as
    /// `block_layout`; 0 = none.
    pub max_block_height_m: f64,
    /// One block per foot pair (default) or per foot.
    pub block_layout: BlockLayout,
    /// The trunk mass is scaled by a factor uniform in `[1 - v, 1 + v]`.
    pub mass_variation: f64,
    /// The trunk inertia is scaled by a factor uniform in `[1 - v, 1 + v]`, drawn independently.
    pub inertia_variation: f64,
    /// Fixed block heights under the feet (m, a1-model leg order FR, FL, RR, RL), added to
    /// the random ones (the random draws are made either way, so seeds stay comparable).
    pub fixed_block_heights_m: Option<[f64; NUM_LEGS]>,
}

impl NoiseSettings {
    /// Checks the ranges.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] for negative, non-finite or too large values.
    pub fn validate(&self) -> Result<()> {
        let check = |field: &'static str, v: f64, max: f64| {
            if v.is_finite() && (0.0..=max).contains(&v) {
                Ok(())
            } else {
                Err(Error::InvalidSetting {
                    field,
                    reason: format!("{v} is not in [0, {max}]"),
                })
            }
        };
        check("noise.max_block_height_m", self.max_block_height_m, 0.3)?;
        for h in self.fixed_block_heights_m.iter().flatten() {
            check("noise.fixed_block_heights_m", *h, 0.3)?;
        }
        check("noise.mass_variation", self.mass_variation, 0.5)?;
        check("noise.inertia_variation", self.inertia_variation, 0.5)
    }

    /// Draws one episode's noise from `seed`.
    pub fn draw(&self, seed: u64) -> NoiseSample {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut unit = || -> f64 { rng.random::<f64>() };
        let draws: [f64; NUM_LEGS] = std::array::from_fn(|_| self.max_block_height_m * unit());
        // a1-model leg order FR, FL, RR, RL: the front pair takes the first draw, the rear pair
        // the third, so a per-foot and a paired draw of one seed share their FR and RR heights.
        let mut block_heights_m = match self.block_layout {
            BlockLayout::PerFoot => draws,
            BlockLayout::FrontRear => [draws[0], draws[0], draws[2], draws[2]],
        };
        if let Some(fixed) = self.fixed_block_heights_m {
            for (h, f) in block_heights_m.iter_mut().zip(fixed) {
                *h += f;
            }
        }
        let mass_scale = 1.0 + self.mass_variation * (2.0 * unit() - 1.0);
        let inertia_scale = 1.0 + self.inertia_variation * (2.0 * unit() - 1.0);
        NoiseSample {
            block_heights_m,
            mass_scale,
            inertia_scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every preset's name is one string: serde name, `Display` and `FromStr`.
    #[test]
    fn preset_names_round_trip_through_from_str_display_and_serde() {
        for preset in NoisePreset::ALL {
            let name = preset.to_string();
            assert_eq!(name, preset.name());
            assert_eq!(name.parse::<NoisePreset>().unwrap(), preset);
            let json = serde_json::to_value(preset).unwrap();
            assert_eq!(json, serde_json::Value::String(name.clone()));
            assert_eq!(serde_json::from_value::<NoisePreset>(json).unwrap(), preset);
        }
        let err = "blocks-3cm".parse::<NoisePreset>().unwrap_err().to_string();
        assert_eq!(
            err,
            "unknown noise preset 'blocks-3cm' (known: ideal, blocks-5cm, blocks-10cm, \
             blocks-5cm-per-foot, blocks-10cm-per-foot, front-block-6cm)"
        );
    }

    #[test]
    fn draws_are_seeded_and_within_range() {
        for preset in [NoisePreset::Blocks10cm, NoisePreset::Blocks10cmPerFoot] {
            let s = preset.settings();
            assert_eq!(s.draw(3), s.draw(3));
            assert_ne!(s.draw(3), s.draw(4));
            for seed in 0..200 {
                let n = s.draw(seed);
                assert!(n.block_heights_m.iter().all(|h| (0.0..=0.1).contains(h)));
                assert!((0.95..=1.05).contains(&n.mass_scale));
                assert!((0.95..=1.05).contains(&n.inertia_scale));
            }
        }
        assert_eq!(NoisePreset::Ideal.settings().draw(9), NoiseSample::NONE);
        let front = NoisePreset::FrontBlock6cm.settings().draw(5);
        assert_eq!(front.block_heights_m, [0.06, 0.06, 0.0, 0.0]);
        assert_eq!((front.mass_scale, front.inertia_scale), (1.0, 1.0));
    }

    #[test]
    fn paired_blocks_are_one_height_per_foot_pair_and_per_foot_blocks_are_not() {
        let paired = NoisePreset::Blocks10cm.settings();
        let per_foot = NoisePreset::Blocks10cmPerFoot.settings();
        let (mut front_higher, mut rear_higher) = (0, 0);
        for seed in 0..200 {
            let [fr, fl, rr, rl] = paired.draw(seed).block_heights_m;
            assert_eq!((fr, rr), (fl, rl), "seed {seed}");
            front_higher += usize::from(fr > rr);
            rear_higher += usize::from(rr > fr);
            let [pfr, pfl, prr, prl] = per_foot.draw(seed).block_heights_m;
            assert_ne!(pfr, pfl, "seed {seed}");
            assert_ne!(prr, prl, "seed {seed}");
            // One seed shares its FR and RR draws, its masses and its inertias across layouts.
            assert_eq!((pfr, prr), (fr, rr));
            assert_eq!(per_foot.draw(seed).mass_scale, paired.draw(seed).mass_scale);
        }
        // Both over- and under-pitching starts are drawn (independent heights).
        assert!(
            front_higher > 70 && rear_higher > 70,
            "{front_higher} {rear_higher}"
        );
    }

    #[test]
    fn serde_names_equal_the_command_line_names() {
        for p in NoisePreset::ALL {
            let json = serde_json::to_string(&p).unwrap();
            assert_eq!(json, format!("\"{}\"", p.name()));
            assert_eq!(serde_json::from_str::<NoisePreset>(&json).unwrap(), p);
        }
    }

    #[test]
    fn presets_parse_by_name_and_unknown_names_are_errors() {
        assert_eq!(
            "blocks-5cm".parse::<NoisePreset>().unwrap(),
            NoisePreset::Blocks5cm
        );
        let err = "blocks-7cm".parse::<NoisePreset>().unwrap_err().to_string();
        assert!(
            err.contains("blocks-7cm") && err.contains("blocks-10cm"),
            "{err}"
        );
    }
}
