//! `cargo xtask cluster-test`: the Slurm job-array campaign (`scripts/slurm/campaign.sbatch`) run
//! end to end on a single-node Slurm cluster started on this machine.
//!
//! 1. Installs Debian's Slurm and MUNGE (`slurmctld slurmd slurm-client munge`) when missing.
//! 2. Starts, in a scratch directory, `munged` (its own key and socket), `slurmctld` and `slurmd`
//!    on free localhost ports: one node with this machine's CPUs, `proctrack/linuxproc`, no
//!    cgroups, no accounting.
//! 3. Submits the script for a 40-run campaign of a shortened `faults.toml` in 4 shards, waits
//!    for the array and the merge, and checks that the merged `campaign.json` and `runs.csv` are
//!    byte-identical to the same campaign run unsharded.
//! 4. Submits it again with shard 2's output directory taken by a file sac-sim did not write:
//!    that task fails, and the merge must fail naming shard 2 and write nothing.
//! 5. Stops the daemons it started, by their pids — on failure too — and removes the directory
//!    (kept on failure, with the daemons' and jobs' logs).

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use std::{env, fs, thread};

const RUNS: u64 = 40;
const SHARDS: u64 = 4;
const SEED: u64 = 3;
const JOB_TIMEOUT: Duration = Duration::from_secs(600);

/// The entry point of `cargo xtask cluster-test`.
pub fn run(args: &[String]) -> Result<(), String> {
    if let Some(a) = args.first() {
        return Err(format!(
            "cluster-test: unknown option `{a}` (it takes none)"
        ));
    }
    let tools = [
        "munged",
        "slurmctld",
        "slurmd",
        "sbatch",
        "squeue",
        "sinfo",
        "scontrol",
    ];
    if tools.iter().any(|t| !super::has_tool(t)) {
        super::apt_install(
            "cluster-test",
            "Slurm and MUNGE",
            &["slurmctld", "slurmd", "slurm-client", "munge"],
        )?;
    }
    let root = super::workspace_root();
    let sim = super::sim_debug_binary()?;
    let dir = env::temp_dir().join(format!("sac-cluster-test-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut cluster = Cluster::start(&dir)?;
    let result = check(&mut cluster, &root, &sim);
    let stopped = cluster.stop();
    match (result, stopped) {
        (Ok(()), Ok(())) => {
            let _ = fs::remove_dir_all(&dir);
            println!(
                "slurm array campaign: {SHARDS} shards merged, byte-identical to the unsharded campaign"
            );
            Ok(())
        }
        (Err(e), _) | (Ok(()), Err(e)) => Err(format!(
            "cluster-test: {e}\n(the cluster's and the jobs' logs are in {})",
            dir.display()
        )),
    }
}

/// The checks, on a running cluster.
fn check(cluster: &mut Cluster, root: &Path, sim: &Path) -> Result<(), String> {
    let dir = cluster.dir.clone();
    let scenario = dir.join("faults-short.toml");
    let text = fs::read_to_string(root.join("crates/sim/scenarios/faults.toml"))
        .map_err(|e| format!("cannot read faults.toml: {e}"))?;
    let short = text.replacen("duration = 60.0", "duration = 6.0", 1);
    if short == text {
        return Err("faults.toml no longer has `duration = 60.0` to shorten".into());
    }
    fs::write(&scenario, short).map_err(|e| format!("cannot write {}: {e}", scenario.display()))?;

    // The reference: the same campaign, unsharded, on this machine.
    let whole = dir.join("whole");
    let mut c = Command::new(sim);
    c.args(["campaign", "--scenario"])
        .arg(&scenario)
        .args([
            "--runs",
            &RUNS.to_string(),
            "--seed",
            &SEED.to_string(),
            "--out",
        ])
        .arg(&whole)
        .stdout(Stdio::null());
    super::run(c)?;

    let started = Instant::now();
    let out = dir.join("slurm");
    let jobs = cluster.submit(root, sim, &scenario, &out)?;
    cluster.wait(&jobs)?;
    let seconds = started.elapsed().as_secs_f64();
    let merge = jobs.last().map(String::as_str).unwrap_or_default();
    let state = cluster.job_state(merge)?;
    if state != "COMPLETED" {
        let log = fs::read_to_string(out.join("logs/merge.out")).unwrap_or_default();
        return Err(format!("the merge job ended {state}: {}", log.trim()));
    }
    for file in ["campaign.json", "runs.csv"] {
        let (a, b) = (whole.join(file), out.join("campaign").join(file));
        let (a, b) = (
            fs::read(&a).map_err(|e| format!("cannot read {}: {e}", a.display()))?,
            fs::read(&b).map_err(|e| format!("the merge wrote no {file}: {e}")),
        );
        if a != b? {
            return Err(format!(
                "the Slurm campaign's {file} differs from the unsharded campaign's"
            ));
        }
    }
    eprintln!(
        "xtask cluster-test: {RUNS} runs in {SHARDS} array tasks and the merge, {seconds:.1} s from submission to the merged campaign"
    );

    // A failed task: shard 2's output directory is taken by a file sac-sim did not write.
    let failed = dir.join("failed");
    let taken = failed.join("shards/shard-2");
    fs::create_dir_all(&taken).map_err(|e| format!("cannot create {}: {e}", taken.display()))?;
    fs::write(taken.join("notes.txt"), "not sac-sim's\n")
        .map_err(|e| format!("cannot write into {}: {e}", taken.display()))?;
    let jobs = cluster.submit(root, sim, &scenario, &failed)?;
    cluster.wait(&jobs)?;
    let merge = jobs.last().map(String::as_str).unwrap_or_default();
    let log = fs::read_to_string(failed.join("logs/merge.out")).unwrap_or_default();
    let state = cluster.job_state(merge)?;
    let expected = format!("missing shard(s) 2/{SHARDS}");
    if state == "COMPLETED" || !log.contains(&expected) || failed.join("campaign").exists() {
        return Err(format!(
            "with shard 2 failed, the merge job ended {state} and said {:?}; it must fail naming the shard (`{expected}`) and write nothing",
            log.trim()
        ));
    }
    Ok(())
}

/// A single-node Slurm cluster in `dir`, and the pids of its daemons.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    pid_files: Vec<PathBuf>,
    jobs: Vec<String>,
}

/// A free TCP port on localhost (bound and released: free at this moment).
fn free_port() -> Result<u16, String> {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .map_err(|e| format!("no free localhost port: {e}"))
}

fn hostname() -> Result<String, String> {
    let name = fs::read_to_string("/proc/sys/kernel/hostname")
        .map_err(|e| format!("cannot read the hostname: {e}"))?;
    Ok(name
        .trim()
        .split('.')
        .next()
        .unwrap_or("localhost")
        .to_string())
}

impl Cluster {
    /// Starts munged, slurmctld and slurmd with their files in `dir`.
    fn start(dir: &Path) -> Result<Self, String> {
        let path = |name: &str| dir.join(name);
        let io = |e: std::io::Error| format!("cannot set up the cluster in {}: {e}", dir.display());
        for sub in ["state", "spool"] {
            fs::create_dir_all(path(sub)).map_err(io)?;
        }
        let mut key = vec![0_u8; 1024];
        fs::File::open("/dev/urandom")
            .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut key))
            .map_err(io)?;
        fs::write(path("munge.key"), &key).map_err(io)?;
        {
            use std::os::unix::fs::PermissionsExt;
            fs::set_permissions(path("munge.key"), fs::Permissions::from_mode(0o400))
                .map_err(io)?;
        }
        let host = hostname()?;
        let cpus = thread::available_parallelism().map_or(1, |n| n.get());
        let (ctld_port, d_port) = (free_port()?, free_port()?);
        let d = dir.display();
        let conf = format!(
            "# A single-node cluster for `cargo xtask cluster-test`.\n\
             ClusterName=sac\nSlurmctldHost={host}(127.0.0.1)\nSlurmUser=root\nSlurmdUser=root\n\
             AuthType=auth/munge\nAuthInfo=socket={d}/munge.sock\nCredType=cred/munge\n\
             SlurmctldPort={ctld_port}\nSlurmdPort={d_port}\n\
             StateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
             SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\n\
             SlurmctldLogFile={d}/slurmctld.log\nSlurmdLogFile={d}/slurmd.log\n\
             ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
             JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n\
             SchedulerType=sched/builtin\nSelectType=select/cons_tres\nSelectTypeParameters=CR_Core\n\
             MpiDefault=none\nReturnToService=2\n\
             NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} State=UNKNOWN\n\
             PartitionName=sac Nodes={host} Default=YES MaxTime=INFINITE State=UP\n"
        );
        fs::write(path("slurm.conf"), conf).map_err(io)?;
        let mut cluster = Self {
            dir: dir.to_path_buf(),
            conf: path("slurm.conf"),
            pid_files: Vec::new(),
            jobs: Vec::new(),
        };
        let started = cluster.start_daemons();
        if let Err(e) = started {
            let _ = cluster.stop();
            return Err(format!("{e} (logs in {d})"));
        }
        Ok(cluster)
    }

    fn start_daemons(&mut self) -> Result<(), String> {
        let dir = self.dir.clone();
        let arg = |name: &str| dir.join(name).display().to_string();
        let mut munged = Command::new("munged");
        munged.args([
            format!("--key-file={}", arg("munge.key")),
            format!("--socket={}", arg("munge.sock")),
            format!("--pid-file={}", arg("munged.pid")),
            format!("--log-file={}", arg("munged.log")),
            format!("--seed-file={}", arg("munged.seed")),
            "--force".to_string(),
        ]);
        self.daemon(munged, "munged.pid")?;
        self.daemon(self.slurm("slurmctld"), "slurmctld.pid")?;
        self.daemon(self.slurm("slurmd"), "slurmd.pid")?;
        // The node registers within seconds.
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let out = self.output(self.slurm("sinfo").args(["-h", "-o", "%T"]))?;
            if out.trim() == "idle" {
                return Ok(());
            }
            if Instant::now() > deadline {
                return Err(format!(
                    "the node did not come up (sinfo says {:?})",
                    out.trim()
                ));
            }
            thread::sleep(Duration::from_millis(250));
        }
    }

    /// A Slurm command on this cluster.
    fn slurm(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    /// Starts a daemon (it forks and writes `pid_file`) and keeps its pid file to stop it.
    fn daemon(&mut self, cmd: Command, pid_file: &str) -> Result<(), String> {
        let pid_file = self.dir.join(pid_file);
        // Known before the start, so that a half-started daemon is stopped too.
        self.pid_files.push(pid_file.clone());
        super::run(cmd)?;
        let deadline = Instant::now() + Duration::from_secs(20);
        while !pid_file.exists() {
            if Instant::now() > deadline {
                return Err(format!("{} was not written", pid_file.display()));
            }
            thread::sleep(Duration::from_millis(100));
        }
        Ok(())
    }

    fn output(&self, cmd: &mut Command) -> Result<String, String> {
        let shown = format!("{cmd:?}");
        let out = cmd
            .output()
            .map_err(|e| format!("could not start {shown}: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "{shown} failed: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        Ok(String::from_utf8_lossy(&out.stdout).into_owned())
    }

    /// Submits the campaign script; its two job ids (array, merge).
    fn submit(
        &mut self,
        root: &Path,
        sim: &Path,
        scenario: &Path,
        out: &Path,
    ) -> Result<Vec<String>, String> {
        let mut c = self.slurm("bash");
        c.arg(root.join("scripts/slurm/campaign.sbatch"))
            .env("SAC_SIM", sim)
            .env("SAC_SCENARIO", scenario)
            .env("SAC_RUNS", RUNS.to_string())
            .env("SAC_SEED", SEED.to_string())
            .env("SAC_SHARDS", SHARDS.to_string())
            .env("SAC_OUT", out)
            .env("SAC_PARTITION", "sac");
        let ids: Vec<String> = self
            .output(&mut c)?
            .lines()
            .map(|l| l.trim().to_string())
            .filter(|l| !l.is_empty())
            .collect();
        if ids.len() != 2 || ids.iter().any(|i| !i.bytes().all(|b| b.is_ascii_digit())) {
            return Err(format!("the script printed {ids:?}, not two job ids"));
        }
        self.jobs.extend(ids.iter().cloned());
        Ok(ids)
    }

    /// Waits until none of `jobs` is queued or running.
    fn wait(&self, jobs: &[String]) -> Result<(), String> {
        let deadline = Instant::now() + JOB_TIMEOUT;
        loop {
            let queued = self.output(self.slurm("squeue").args(["-h", "-j", &jobs.join(",")]))?;
            if queued.trim().is_empty() {
                return Ok(());
            }
            if Instant::now() > deadline {
                return Err(format!(
                    "jobs {} still queued after {} s:\n{queued}",
                    jobs.join(", "),
                    JOB_TIMEOUT.as_secs()
                ));
            }
            thread::sleep(Duration::from_millis(250));
        }
    }

    /// The state Slurm gives a finished job (`COMPLETED`, `FAILED`, ...).
    fn job_state(&self, job: &str) -> Result<String, String> {
        let text = self.output(self.slurm("scontrol").args(["show", "job", job]))?;
        text.split_whitespace()
            .find_map(|w| w.strip_prefix("JobState="))
            .map(String::from)
            .ok_or_else(|| format!("scontrol shows no state for job {job}"))
    }

    /// Cancels the jobs it submitted and stops the daemons it started, last first.
    fn stop(&mut self) -> Result<(), String> {
        if !self.jobs.is_empty() {
            let _ = self
                .slurm("scancel")
                .args(&self.jobs)
                .stderr(Stdio::null())
                .status();
            self.jobs.clear();
        }
        let mut still = Vec::new();
        for file in self.pid_files.drain(..).rev() {
            let Some(pid) = fs::read_to_string(&file)
                .ok()
                .and_then(|t| t.trim().parse::<u32>().ok())
            else {
                continue;
            };
            if !stop_pid(pid) {
                still.push(format!("{pid} ({})", file.display()));
            }
        }
        if still.is_empty() {
            Ok(())
        } else {
            Err(format!("could not stop the daemons {}", still.join(", ")))
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = self.stop();
    }
}

/// SIGTERM, then SIGKILL after 10 s; `true` once the process is gone.
fn stop_pid(pid: u32) -> bool {
    let alive = || Path::new(&format!("/proc/{pid}")).exists();
    let signal = |s: &str| {
        let _ = Command::new("kill")
            .args([s, &pid.to_string()])
            .stderr(Stdio::null())
            .status();
    };
    signal("-TERM");
    for i in 0..200 {
        if !alive() {
            return true;
        }
        if i == 100 {
            signal("-KILL");
        }
        thread::sleep(Duration::from_millis(100));
    }
    !alive()
}
