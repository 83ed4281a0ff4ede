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

/// The `--robot` folder, loaded when a command first asks for it (commands that do not use a
/// robot never read it).
pub(crate) struct Robot {
    dir: Option<std::path::PathBuf>,
}

impl Robot {
    pub(crate) fn new(dir: Option<std::path::PathBuf>) -> Self {
        Self { dir }
    }

    /// The folder given with `--robot`, if any.
    pub(crate) fn dir(&self) -> Option<&std::path::Path> {
        self.dir.as_deref()
    }

    /// Loads and checks the robot (the bundled A1 without `--robot`).
    ///
    /// # Errors
    /// The folder's load errors, naming the file and the field.
    pub(crate) fn load(&self) -> anyhow::Result<a1_model::RobotFolder> {
        load_robot(self.dir.as_deref())
    }
}

/// The robot folder at `dir` (the bundled A1 for `None`).
///
/// # Errors
/// The folder's load errors, naming the file and the field.
pub(crate) fn load_robot(dir: Option<&std::path::Path>) -> anyhow::Result<a1_model::RobotFolder> {
    use anyhow::Context;
    match dir {
        None => Ok(a1_model::RobotFolder::a1()),
        Some(d) => a1_model::RobotFolder::load(d)
            .with_context(|| format!("--robot {}: loading the robot folder", d.display())),
    }
}

pub(crate) fn version() -> anyhow::Result<()> {
    println!("jumpctl {}", env!("CARGO_PKG_VERSION"));
    #[cfg(feature = "mujoco")]
    println!("libmujoco {}", sim_mujoco::loaded_mujoco_version());
    #[cfg(not(feature = "mujoco"))]
    println!("built without the simulator (feature `mujoco` off)");
    Ok(())
}
