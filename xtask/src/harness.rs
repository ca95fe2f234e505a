//! `cargo xtask campaign ARGS`, `cargo xtask campaign-merge DIR... [--out DIR]` and
//! `cargo xtask tune ARGS`: forwarded to the optimised harness, `sac-sim campaign ARGS`,
//! `sac-sim campaign-merge ARGS` and `sac-sim tune ARGS` (`cargo run --release -p sac-sim --
//! campaign --help` lists ARGS).

/// `cargo xtask campaign --scenario FILE --runs N --seed S [--jobs J] [--shard K/N] [--out DIR]`.
pub fn campaign(args: &[String]) -> Result<(), String> {
    forward("campaign", args)
}

/// `cargo xtask campaign-merge DIR... [--out DIR]`.
pub fn merge(args: &[String]) -> Result<(), String> {
    forward("campaign-merge", args)
}

/// `cargo xtask tune --scenario FILE [--controller NAME] [--budget N] [--seed S] [--jobs J] [--out DIR]`.
pub fn tune(args: &[String]) -> Result<(), String> {
    forward("tune", args)
}

fn forward(subcommand: &str, args: &[String]) -> Result<(), String> {
    let mut all = Vec::with_capacity(args.len() + 1);
    all.push(subcommand.to_string());
    all.extend_from_slice(args);
    super::sim(&all)
}
