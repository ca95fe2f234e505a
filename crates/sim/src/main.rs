//! `sac-sim`: see `sac_sim::cli`.

fn main() {
    // SIGINT, SIGTERM and SIGHUP stop a command cleanly instead of ending the process mid-write.
    if let Err(e) = sac_sim::output::interrupt::catch() {
        eprintln!("warning: {e}; an interrupted command may leave its staging directory behind");
    }
    std::process::exit(sac_sim::cli::main_with(std::env::args_os()));
}
