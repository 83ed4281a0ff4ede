//! One module per subcommand.

#[cfg(feature = "mujoco")]
pub(crate) mod bench;
#[cfg(feature = "mujoco")]
pub(crate) mod eval;
pub(crate) mod export;
pub(crate) mod fs;
#[cfg(feature = "mujoco")]
pub(crate) mod gap;
#[cfg(feature = "mujoco")]
pub(crate) mod jump;
#[cfg(feature = "mujoco")]
pub(crate) mod overlay;
pub(crate) mod plot;
#[cfg(feature = "mujoco")]
pub(crate) mod record;
pub(crate) mod render;
pub(crate) mod report;
#[cfg(feature = "mujoco")]
pub(crate) mod stand;
pub(crate) mod train;
pub(crate) mod trajopt;

pub(crate) fn version() -> anyhow::Result<()> {
    println!("jumpctl {}", env!("CARGO_PKG_VERSION"));
    #[cfg(feature = "mujoco")]
    println!("libmujoco {}", sim_mujoco::loaded_mujoco_version());
    #[cfg(not(feature = "mujoco"))]
    println!("built without the simulator (feature `mujoco` off)");
    Ok(())
}
