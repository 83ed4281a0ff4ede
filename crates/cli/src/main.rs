//! `jumpctl`: the command line of the jumpctl workspace.
fn main() {}
