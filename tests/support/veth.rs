//! A veth pair whose far end lies in a network namespace of its own, where `tpj emulate`
//! serves emulated drives, for tests of the executor on a real network interface. Needs
//! root (namespaces, raw sockets) and iproute2; the namespace, the pair and the
//! processes are removed on drop, also when the test fails.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use tpj_ethercat::{Executor, ExecutorConfig};

/// Runs `ip` with `args`; true when it succeeded.
fn ip(args: &[&str]) -> bool {
    Command::new("ip")
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The namespace, the veth pair and the emulator of one test.
pub struct Veth {
    namespace: String,
    /// The executor's end, in the test's namespace.
    pub master_end: String,
    /// The emulator's end, in `namespace`.
    sub_end: String,
    emulator: Option<Child>,
}

impl Veth {
    /// Creates the namespace and the pair, named `PREFIX{ns,m,s}ID` after the process id
    /// (at most 4 prefix characters keep the names within 15), or says why it cannot.
    pub fn create(prefix: &str) -> Result<Veth, String> {
        // SAFETY: geteuid has no preconditions.
        if unsafe { libc::geteuid() } != 0 {
            return Err("not root: network namespaces and raw sockets need root".into());
        }
        if !ip(&["-V"]) {
            return Err("iproute2 (`ip`) is not installed".into());
        }
        let id = std::process::id() % 100_000;
        let veth = Veth {
            namespace: format!("{prefix}ns{id}"),
            master_end: format!("{prefix}m{id}"),
            sub_end: format!("{prefix}s{id}"),
            emulator: None,
        };
        let (ns, master, sub) = (&veth.namespace, &veth.master_end, &veth.sub_end);
        let steps: [&[&str]; 5] = [
            &["netns", "add", ns],
            &[
                "link", "add", master, "type", "veth", "peer", "name", sub, "netns", ns,
            ],
            &["link", "set", master, "up"],
            &["-n", ns, "link", "set", sub, "up"],
            &["-n", ns, "link", "set", "lo", "up"],
        ];
        for step in steps {
            if !ip(step) {
                return Err(format!("`ip {}` failed (no permission?)", step.join(" ")));
            }
        }
        Ok(veth)
    }

    /// Starts `tpj emulate --drives DRIVES` on the far end and gives it half a second.
    pub fn emulate(&mut self, drives: &str) {
        let tpj = env!("CARGO_BIN_EXE_tpj");
        let child = Command::new("ip")
            .args(["netns", "exec", &self.namespace, tpj, "emulate"])
            .args(["--interface", &self.sub_end, "--drives", drives])
            .stdout(Stdio::null())
            .spawn()
            .expect("ip netns exec starts tpj emulate");
        self.emulator = Some(child);
        // Time to open its socket: frames sent before are lost, and the executor's
        // discovery then waits out its 10 s step limit before it tries again.
        std::thread::sleep(Duration::from_millis(500));
    }

    /// Opens the executor on the near end, retrying for up to 30 s while the emulator
    /// starts.
    pub fn open(&self, config: &ExecutorConfig) -> Executor {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            match Executor::open(&self.master_end, config) {
                Ok(e) => return e,
                Err(e) if Instant::now() < deadline => {
                    eprintln!("waiting for the emulator: {e}");
                    std::thread::sleep(Duration::from_millis(200));
                }
                Err(e) => panic!("the executor does not open {}: {e}", self.master_end),
            }
        }
    }
}

/// Ends `child` gently: SIGINT (tpj emulate and tshark finish cleanly on it), up to 5 s
/// to exit, then SIGKILL.
pub fn interrupt(child: &mut Child) {
    // SAFETY: plain kill(2) of our own child.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let deadline = Instant::now() + Duration::from_secs(5);
    while Instant::now() < deadline {
        if let Ok(Some(_)) = child.try_wait() {
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
}

impl Drop for Veth {
    fn drop(&mut self) {
        if let Some(child) = &mut self.emulator {
            interrupt(child);
        }
        ip(&["link", "del", &self.master_end]);
        ip(&["netns", "del", &self.namespace]);
    }
}
