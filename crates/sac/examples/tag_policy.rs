//! Records the environment a policy file was trained for, in a file that does not say:
//! `cargo run -p sac --example tag_policy -- <policy.sacp> <env id, e.g. jump/a1>`.
//! The file is rewritten atomically with the same network and normalizer; a file that already
//! records another environment is refused.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (Some(path), Some(id)) = (args.next().map(PathBuf::from), args.next()) else {
        return Err("usage: tag_policy <policy.sacp> <environment id>".into());
    };
    let policy = sac::Policy::load(&path)?;
    policy.check_env_id(&id, &path)?;
    let tagged = policy.clone().with_env_id(id.clone());
    tagged.save(&path)?;
    let back = sac::Policy::load(&path)?;
    if back.env_id() != id
        || back.act(&vec![0.0; back.obs_dim()])? != policy.act(&vec![0.0; policy.obs_dim()])?
    {
        return Err(format!("{}: the rewritten file does not read back", path.display()).into());
    }
    println!("{}: environment `{id}`", path.display());
    Ok(())
}
