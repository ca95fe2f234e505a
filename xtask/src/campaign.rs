//! `cargo xtask campaign ARGS` and `cargo xtask campaign-merge DIR... [--out DIR]`: forwarded to
//! the optimised harness, `sac-sim campaign ARGS` and `sac-sim campaign-merge ARGS`
//! (`cargo run --release -p sac-sim -- campaign --help` lists ARGS).

/// `cargo xtask campaign --scenario FILE --runs N --seed S [--jobs J] [--shard K/N] [--out DIR]`.
pub fn run(args: &[String]) -> Result<(), String> {
    forward("campaign", args)
}

/// `cargo xtask campaign-merge DIR... [--out DIR]`.
pub fn merge(args: &[String]) -> Result<(), String> {
    forward("campaign-merge", args)
}

fn forward(subcommand: &str, args: &[String]) -> Result<(), String> {
    let mut all = Vec::with_capacity(args.len() + 1);
    all.push(subcommand.to_string());
    all.extend_from_slice(args);
    super::sim(&all)
}
