//! The firmware builds, each fact once: the firmware's board modules take their names from
//! here, `cargo xtask firmware` builds and measures each entry, the CLI's `qemu-<name>`
//! backends boot them, and `firmware/qemu-runner.sh` (`cargo run` in firmware/) is generated
//! from this table by xtask (a test checks it is current).

/// One firmware build: how cargo builds it and how QEMU boots it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Build {
    /// `m4f` or `m7`: the name in the Hello message, the ELF's and the backend's (`qemu-<name>`).
    pub name: &'static str,
    /// The firmware's cargo feature that selects this build.
    pub feature: &'static str,
    /// Extra rustflags of this build (beyond firmware/.cargo/config.toml's).
    pub rustflags: &'static [&'static str],
    /// The stepper's scalar type, as in the Hello message.
    pub scalar: &'static str,
    /// QEMU `-machine`, also the board name in the Hello message.
    pub machine: &'static str,
    /// QEMU `-cpu`.
    pub cpu: &'static str,
    /// The board's core clock, Hz (QEMU's boards: 25 MHz).
    pub clock_hz: u32,
}

/// Instructions that one work unit of the core (`isolator_core::work`: an internal step of the
/// exact law) takes at worst on either build: at most 8 transitions
/// (`isolator_core::MAX_EVENTS_PER_STEP`) and 2 more segments, each of at most about 4,500
/// instructions (a step with one transition, two segments, takes at most 9,080 on the m7 under
/// QEMU): 10 × 4,500 with a margin.
pub const WORST_INSTRUCTIONS_PER_UNIT: f64 = 64_000.0;

/// The firmware answers the link within this long even if every unit of a step were the worst, s
/// (391 units per step at QEMU's 25 MHz; a typical unit takes under 600 instructions).
pub const ANSWER_WITHIN_S: f64 = 1.0;

impl Build {
    /// Cortex-M4F, f32 stepper, QEMU `mps2-an386`.
    pub const M4F: Build = Build {
        name: "m4f",
        feature: "m4f",
        rustflags: &[],
        scalar: "f32",
        machine: "mps2-an386",
        cpu: "cortex-m4",
        clock_hz: 25_000_000,
    };
    /// Cortex-M7 with the double-precision FPU, f64 stepper, QEMU `mps2-an500`.
    pub const M7: Build = Build {
        name: "m7",
        feature: "m7",
        rustflags: &["-C", "target-cpu=cortex-m7"],
        scalar: "f64",
        machine: "mps2-an500",
        cpu: "cortex-m7",
        clock_hz: 25_000_000,
    };
    /// Every build, the default (the runner's fallback) first.
    pub const ALL: [Build; 2] = [Build::M4F, Build::M7];

    /// The most work units (`isolator_core::work`) one step may take on this build, its limit
    /// for `Simulator::configure_within`: even at its worst a step ends within
    /// [`ANSWER_WITHIN_S`] of the clock, so that the device never goes deaf to the link for
    /// longer. (Whether a real-time run keeps its period is the overrun count's to say.)
    pub fn work_limit(&self) -> f64 {
        ANSWER_WITHIN_S * self.clock_hz as f64 / WORST_INSTRUCTIONS_PER_UNIT
    }

    /// The firmware ELF's file name, `isolator-<name>.elf` (in [`elf_dir`]).
    #[cfg(feature = "std")]
    pub fn elf_name(&self) -> std::string::String {
        std::format!("isolator-{}.elf", self.name)
    }

    /// The on-target tests' ELF file name, `isolator-<name>-selftest.elf`.
    #[cfg(feature = "std")]
    pub fn selftest_elf_name(&self) -> std::string::String {
        std::format!("isolator-{}-selftest.elf", self.name)
    }
}

/// Where `cargo xtask firmware` puts the ELFs: `<target>/firmware/`, under cargo's target
/// directory `target` (the CLI's qemu backends look there unless ISOLATOR_FIRMWARE_DIR says).
#[cfg(feature = "std")]
pub fn elf_dir(target: &std::path::Path) -> std::path::PathBuf {
    target.join("firmware")
}

/// QEMU's options shared by every firmware run beside `-machine`, `-cpu`, the serial port and
/// `-kernel`: no display or monitor, `-icount shift=0,sleep=off` (SysTick counts 1 tick per
/// 40 instructions, so step times are instruction counts) and semihosting on the host's stdout.
pub const QEMU_ARGS: [&str; 8] = [
    "-display",
    "none",
    "-monitor",
    "none",
    "-icount",
    "shift=0,sleep=off",
    "-semihosting-config",
    "enable=on,target=native",
];

/// Byte-wise `a == b` at compile time (the firmware checks its board and scalar against the table).
pub const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_features_and_machines_are_unique() {
        for b in Build::ALL {
            assert_eq!(Build::ALL.iter().filter(|o| o.name == b.name).count(), 1);
            assert_eq!(Build::ALL.iter().filter(|o| o.feature == b.feature).count(), 1);
            assert_eq!(Build::ALL.iter().filter(|o| o.machine == b.machine).count(), 1);
        }
        assert!(same("mps2-an386", Build::M4F.machine) && !same("m4f", "m7") && !same("m7", "m4"));
    }
}
