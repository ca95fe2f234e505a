//! `sac-sim`: see `sac_sim::cli`.

fn main() {
    std::process::exit(sac_sim::cli::main_with(std::env::args_os()));
}
