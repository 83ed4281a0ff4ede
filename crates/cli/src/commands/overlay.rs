//! The corrected model of `jumpctl gap` (an overlay file) applied to the env of `jumpctl eval`
//! and `jumpctl train`.

use std::path::Path;

use anyhow::Context;

/// `settings` with the overlay's effects on top. An identified battery voltage or power
/// becomes both the plant's limit and what the controller believes. Effects the env cannot
/// represent ([`jump_env::EnvSettings::with_overlay`] says which) are an error naming them,
/// unless `partial`, when they are left out with a warning.
pub(crate) fn apply(
    settings: &jump_env::EnvSettings,
    robot: &str,
    path: &Path,
    partial: bool,
) -> anyhow::Result<jump_env::EnvSettings> {
    let overlay = model_gap::Overlay::load(path)
        .with_context(|| format!("loading the model overlay {}", path.display()))?;
    overlay
        .check_robot(robot)
        .with_context(|| format!("model overlay {}", path.display()))?;
    let o = settings
        .with_overlay(
            &overlay,
            jump_env::EnvOverlayOptions {
                limits_into_controller: true,
            },
        )
        .with_context(|| format!("applying the model overlay {}", path.display()))?;
    if !o.unsupported.is_empty() {
        let list = o
            .unsupported
            .iter()
            .map(|u| format!("{:?} = {} ({})", u.kind, u.value, u.reason))
            .collect::<Vec<_>>()
            .join("; ");
        if !partial {
            anyhow::bail!(
                "model overlay {}: the env cannot represent {list}; pass --partial-overlay \
                 to use the other effects",
                path.display()
            );
        }
        eprintln!("warning: model overlay {}: left out {list}", path.display());
    }
    eprintln!("model overlay {}: applied {:?}", path.display(), o.applied);
    Ok(o.settings)
}
