//! The firmware under QEMU: `qemu-m4f` (Cortex-M4F, f32, mps2-an386) and `qemu-m7` (Cortex-M7,
//! f64, mps2-an500). The host listens on an ephemeral loopback port, QEMU connects UART0 to it
//! as a client (`nodelay=on`), and the run is driven over the `isolator-link` protocol. QEMU
//! runs with `-icount shift=0,sleep=off`, so the step times the firmware reports are
//! instruction counts. QEMU is killed when the session ends, on error too.

use super::Backend;
use crate::scenario::Scenario;
use crate::trajectory::{Trajectory, COLUMNS};
use anyhow::{anyhow, bail, Context, Result};
use isolator_core::{Excitation, ParamError, Params, Real, Simulator, PARAMETERS};
use isolator_link::builds::{elf_dir, QEMU_ARGS};
use isolator_link::{
    decode_body, encode_frame, Ack, DecodeError, Decoder, DoneInfo, ErrorInfo, FrameError, HelloInfo, Param, Request,
    RequestKind, Response, RunSpec, SampleMsg, MAX_BATCH, MAX_PAYLOAD, MAX_WIRE, PROTOCOL_VERSION, RESPONSE_VARIANTS,
};
use std::io::{Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The firmware builds (`isolator_link::builds`, the table xtask builds them from).
pub use isolator_link::builds::Build;

/// The ELF of `build`: `$ISOLATOR_FIRMWARE_DIR/isolator-<build>.elf`, by default under
/// `<target dir>/firmware/`, where `cargo xtask firmware` puts it.
pub fn elf(build: Build) -> Result<PathBuf> {
    let dir = match std::env::var_os("ISOLATOR_FIRMWARE_DIR") {
        Some(d) => PathBuf::from(d),
        None => elf_dir(&target_dir()),
    };
    let elf = dir.join(build.elf_name());
    if !elf.is_file() {
        bail!(
            "firmware {} not found; build it with `cargo xtask firmware` (or set ISOLATOR_FIRMWARE_DIR to the folder holding {})",
            elf.display(),
            build.elf_name()
        );
    }
    Ok(elf)
}

/// Cargo's target directory of this workspace (honours CARGO_TARGET_DIR).
fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target"))
}

/// Kills and reaps QEMU when dropped, whatever ended the session.
struct ChildGuard(Child);

impl Drop for ChildGuard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// What the reader thread saw on the link.
#[derive(Debug)]
pub enum Received {
    Msg(Response),
    /// A frame from the device that failed its checks (should never happen).
    BadFrame(FrameError),
    BadBody(DecodeError),
    /// The device closed the link (QEMU exited).
    Closed,
}

/// How long to wait for QEMU to connect and for each reply.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(20);
/// Longest wait for one message from the device.
pub const REPLY_TIMEOUT: Duration = Duration::from_secs(60);

/// A running QEMU with the firmware, and the link to it.
pub struct Session {
    build: Build,
    stream: TcpStream,
    rx: Receiver<Received>,
    stderr: Arc<Mutex<String>>,
    /// What the device said about itself.
    pub hello: HelloInfo,
    // Declared last: dropped after the socket is shut down.
    child: ChildGuard,
}

impl Drop for Session {
    fn drop(&mut self) {
        let _ = self.stream.shutdown(Shutdown::Both);
        let _ = self.child.0.kill();
    }
}

impl Session {
    /// Starts QEMU with the build's ELF and exchanges Hello.
    pub fn start(build: Build) -> Result<Self> {
        let elf = elf(build)?;
        let listener = TcpListener::bind("127.0.0.1:0").context("cannot listen on 127.0.0.1")?;
        let port = listener.local_addr()?.port();
        let mut cmd = Command::new("qemu-system-arm");
        cmd.args(["-machine", build.machine, "-cpu", build.cpu])
            .args(QEMU_ARGS)
            .arg("-chardev")
            .arg(format!("socket,id=u0,host=127.0.0.1,port={port},server=off,nodelay=on"))
            .args(["-serial", "chardev:u0"])
            .arg("-kernel")
            .arg(&elf)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let child = cmd.spawn().map_err(|e| {
            anyhow!("cannot start qemu-system-arm ({e}); install it with `cargo xtask setup` (Debian package qemu-system-arm)")
        })?;
        let mut child = ChildGuard(child);
        let stderr = Arc::new(Mutex::new(String::new()));
        if let Some(mut err) = child.0.stderr.take() {
            let sink = stderr.clone();
            std::thread::spawn(move || {
                let mut s = String::new();
                let _ = err.read_to_string(&mut s);
                if let Ok(mut g) = sink.lock() {
                    g.push_str(&s);
                }
            });
        }
        listener.set_nonblocking(true)?;
        let deadline = Instant::now() + CONNECT_TIMEOUT;
        let stream = loop {
            match listener.accept() {
                Ok((s, _)) => break s,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    if let Some(status) = child.0.try_wait()? {
                        std::thread::sleep(Duration::from_millis(50));
                        bail!(
                            "qemu-system-arm exited ({status}) before connecting: {}",
                            stderr.lock().map(|s| s.trim().to_string()).unwrap_or_default()
                        );
                    }
                    if Instant::now() > deadline {
                        bail!("qemu-system-arm did not connect to 127.0.0.1:{port} within {CONNECT_TIMEOUT:?}");
                    }
                    std::thread::sleep(Duration::from_millis(2));
                }
                Err(e) => return Err(e).context("accepting QEMU's connection"),
            }
        };
        stream.set_nonblocking(false)?;
        stream.set_nodelay(true)?;
        let (tx, rx) = mpsc::channel();
        let mut reader = stream.try_clone()?;
        std::thread::spawn(move || {
            let mut d = Decoder::new();
            let mut buf = [0u8; 4096];
            loop {
                let n = match reader.read(&mut buf) {
                    Ok(0) | Err(_) => {
                        let _ = tx.send(Received::Closed);
                        return;
                    }
                    Ok(n) => n,
                };
                for &b in &buf[..n] {
                    let item = match d.push(b) {
                        None => continue,
                        Some(Err(e)) => Received::BadFrame(e),
                        Some(Ok(body)) => match decode_body::<Response>(body, RESPONSE_VARIANTS) {
                            Ok(m) => Received::Msg(m),
                            Err(e) => Received::BadBody(e),
                        },
                    };
                    if tx.send(item).is_err() {
                        return;
                    }
                }
            }
        });
        let placeholder = HelloInfo {
            protocol: 0,
            build: Default::default(),
            board: Default::default(),
            scalar: Default::default(),
            capabilities: 0,
            max_batch: 0,
            queue: 0,
            clock_hz: 0,
        };
        let mut s = Session {
            build,
            stream,
            rx,
            stderr,
            hello: placeholder,
            child,
        };
        s.send(&Request::Hello)?;
        match s.recv()? {
            Response::Hello(h) => {
                if h.protocol != PROTOCOL_VERSION || h.build.as_str() != build.name {
                    bail!(
                        "{}: the device speaks protocol {} as build `{}`; this host speaks {} and expected `{}`",
                        elf.display(),
                        h.protocol,
                        h.build,
                        PROTOCOL_VERSION,
                        build.name
                    );
                }
                s.hello = h;
            }
            other => bail!("expected Hello from the device, got {other:?}"),
        }
        Ok(s)
    }

    pub fn build(&self) -> Build {
        self.build
    }

    /// Process id of this session's QEMU.
    pub fn qemu_pid(&self) -> u32 {
        self.child.0.id()
    }

    /// Sends one request as a frame.
    pub fn send(&mut self, req: &Request) -> Result<()> {
        let mut raw = [0u8; MAX_PAYLOAD];
        let mut wire = [0u8; MAX_WIRE];
        let n = encode_frame(req, &mut raw, &mut wire).ok_or_else(|| anyhow!("request too large for a frame"))?;
        self.send_raw(&wire[..n])
    }

    /// Sends bytes as they are (for link robustness tests).
    pub fn send_raw(&mut self, bytes: &[u8]) -> Result<()> {
        self.stream.write_all(bytes).context("writing to the QEMU link")
    }

    /// The next thing the reader saw, or `None` after `timeout`.
    pub fn recv_raw(&mut self, timeout: Duration) -> Option<Received> {
        match self.rx.recv_timeout(timeout) {
            Ok(r) => Some(r),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => Some(Received::Closed),
        }
    }

    /// The next message from the device; fails on a bad frame, a closed link or a timeout.
    pub fn recv(&mut self) -> Result<Response> {
        match self.recv_raw(REPLY_TIMEOUT) {
            Some(Received::Msg(m)) => Ok(m),
            Some(Received::BadFrame(e)) => bail!("bad frame from the device: {e:?}"),
            Some(Received::BadBody(e)) => bail!("undecodable message from the device: {e:?}"),
            Some(Received::Closed) => bail!(
                "QEMU closed the link: {}",
                self.stderr.lock().map(|s| s.trim().to_string()).unwrap_or_default()
            ),
            None => bail!(
                "no reply from the {} firmware within {REPLY_TIMEOUT:?}",
                self.build.name
            ),
        }
    }

    /// Waits for the Ack of `kind`; an Error reply becomes an error naming what the device named.
    pub fn expect_ack(&mut self, kind: RequestKind) -> Result<Ack> {
        match self.recv()? {
            Response::Ack(a) if a.request == kind => Ok(a),
            Response::Error(e) => Err(device_error(&e)),
            other => bail!("expected Ack of {kind:?}, got {other:?}"),
        }
    }

    /// Sends every parameter by its shared name; the device answers Ack or names the bad one.
    pub fn configure(&mut self, params: &Params) -> Result<()> {
        let mut list = heapless::Vec::<Param, { isolator_link::MAX_PARAMS }>::new();
        for (i, info) in PARAMETERS.iter().enumerate() {
            let value = params.get_index(i).unwrap_or(f64::NAN);
            list.push(Param {
                name: isolator_link::name_of(info.name),
                value,
            })
            .map_err(|_| anyhow!("more parameters than a Configure holds"))?;
        }
        self.send(&Request::Configure(list))?;
        self.expect_ack(RequestKind::Configure).map(|_| ())
    }

    /// Runs `spec`, feeding `input` (external excitation: one base acceleration per step, at
    /// the step's end) in batches with at most two in flight. Returns the Samples and Done.
    pub fn run(&mut self, spec: &RunSpec, input: Option<&[f64]>) -> Result<(Vec<SampleMsg>, DoneInfo)> {
        self.send(&Request::Run(*spec))?;
        self.expect_ack(RequestKind::Run)?;
        let mut samples = Vec::with_capacity(spec.steps as usize / spec.every.max(1) as usize + 2);
        let input = input.unwrap_or(&[]);
        let mut sent = 0usize;
        let mut in_flight = 0usize;
        loop {
            while in_flight < 2 && sent < input.len() {
                let end = (sent + MAX_BATCH).min(input.len());
                let batch = heapless::Vec::from_slice(&input[sent..end]).map_err(|_| anyhow!("batch too large"))?;
                self.send(&Request::Step(batch))?;
                sent = end;
                in_flight += 1;
            }
            match self.recv()? {
                Response::Sample(s) => samples.push(s),
                Response::Ack(Ack {
                    request: RequestKind::Step,
                    ..
                }) => in_flight = in_flight.saturating_sub(1),
                Response::Done(d) => return Ok((samples, d)),
                Response::Error(e) => return Err(device_error(&e)),
                other => bail!("unexpected message during a run: {other:?}"),
            }
        }
    }
}

/// An Error reply as a message naming the parameter or field.
pub fn device_error(e: &ErrorInfo) -> anyhow::Error {
    if e.param.is_empty() {
        anyhow!("the firmware refused: {:?} ({})", e.code, e.detail)
    } else {
        anyhow!(
            "the firmware refused parameter `{}`: {:?} (detail {})",
            e.param,
            e.code,
            e.detail
        )
    }
}

/// The `qemu-m4f` / `qemu-m7` backend.
pub struct Qemu {
    pub build: Build,
    /// Statistics of the last run.
    pub last_done: Option<DoneInfo>,
    name: String,
}

impl Qemu {
    pub fn new(build: Build) -> Self {
        Qemu {
            build,
            last_done: None,
            name: format!("qemu-{}", build.name),
        }
    }

    /// The run of `sc` on an open session (several scenarios can share one QEMU).
    pub fn run_on(session: &mut Session, sc: &Scenario) -> Result<(Trajectory, DoneInfo)> {
        session.configure(&sc.params)?;
        let times = sc.output_times();
        let n = times.len() - 1;
        let h = sc.output_interval;
        let last = if n > 0 { times[n] - times[n - 1] } else { h };
        let last_step = if (last - h).abs() <= 1e-12 * h { 0.0 } else { last };
        let external = sc.params.excitation == Excitation::External;
        let spec = RunSpec {
            steps: u32::try_from(n).map_err(|_| anyhow!("too many output rows for the firmware"))?,
            h,
            last_step,
            every: 1,
            realtime: false,
            a0: sc.a_in(0.0),
        };
        // The device samples the input at its step rate: a_in at the end of every step.
        let input: Vec<f64> = times[1..].iter().map(|&t| sc.a_in(t)).collect();
        let (samples, done) = session.run(&spec, external.then_some(&input[..]))?;
        if samples.len() != n + 1 || done.steps as usize != n {
            bail!(
                "the firmware returned {} samples over {} steps, expected {} over {n}",
                samples.len(),
                done.steps,
                n + 1
            );
        }
        let mut out = Trajectory {
            rows: Vec::with_capacity(n + 1),
        };
        for s in &samples {
            let t = *times
                .get(s.step as usize)
                .ok_or_else(|| anyhow!("sample of step {} past the end", s.step))?;
            let mut r = [0.0; COLUMNS];
            r[0] = t;
            r[1..].copy_from_slice(&s.outputs);
            out.rows.push(r);
        }
        Ok((out, done))
    }
}

impl Backend for Qemu {
    fn name(&self) -> &str {
        &self.name
    }

    fn run(&mut self, sc: &Scenario) -> Result<Trajectory> {
        // The device's core is the host's in the build's scalar: the host's refusal has the
        // whole message, where the device can send only a code.
        // And within the device's work limit, which is smaller than the host's.
        let (h, limit) = (sc.output_interval, self.build.work_limit());
        fn configure<T: Real>(p: &Params, h: f64, limit: f64) -> Result<(), ParamError> {
            let mut sim = Simulator::<T>::BLANK;
            sim.configure_within(p, h, limit)
        }
        match self.build.scalar {
            "f32" => configure::<f32>(&sc.params, h, limit),
            _ => configure::<f64>(&sc.params, h, limit),
        }
        .with_context(|| format!("{} ({} core) refuses these parameters", self.name, self.build.scalar))?;
        let mut session = Session::start(self.build)?;
        let (traj, d) = Self::run_on(&mut session, sc)?;
        eprintln!(
            "{}: {} steps, {} events, {} overruns, {} instructions/step (event-free {}, min {}, max {}), peak stack {} B ({} B while stepping)",
            self.name,
            d.steps,
            d.events,
            d.overruns,
            d.instructions_per_step,
            d.instructions_event_free,
            d.instructions_min,
            d.instructions_max,
            d.stack_peak,
            d.stack_peak_run
        );
        self.last_done = Some(d);
        Ok(traj)
    }
}
