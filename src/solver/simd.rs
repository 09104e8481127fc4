//! Which instruction set the steppers' hot loop is compiled for.
//!
//! The release profile targets baseline x86-64 (two f64 per SSE2 register);
//! the steps' r-long loops run over four-lane chunks ([`crate::solver::lanes`])
//! that fill one AVX register exactly, so each stepper compiles its step body
//! twice, generic over [`crate::solver::lanes::Wide`]: a portable copy and an
//! AVX2 copy (AVX intrinsics, chosen at run time when the CPU has it). Both
//! copies give bit-identical results: AVX2 only widens the lanes, no
//! operation is reordered, and fused multiply–add (a different rounding) is
//! not used.

/// Whether the CPU runs AVX2 (detected once, cached by std).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

/// Test support: scenarios of the shipped configs and a bitwise comparison
/// of two snapshots (the AVX2 copies must reproduce the scalar bits).
#[cfg(test)]
pub(crate) mod testing {
    use crate::config::Scenario;
    use crate::solver::problem::Snapshot;

    /// The scenario of `configs/<name>` with `overrides`.
    pub fn scenario(name: &str, overrides: &[&str]) -> Scenario {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("configs")
            .join(name);
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let cfg = crate::config::load(&path, &overrides).expect("load config");
        crate::config::build_scenario(&cfg).expect("build scenario")
    }

    /// Panics unless every field of `a` and `b` has the same bits.
    pub fn assert_same_bits(a: &Snapshot, b: &Snapshot, what: &str) {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(a.time.to_bits(), b.time.to_bits(), "{what}: time");
        assert_eq!(a.step, b.step, "{what}: step");
        for (name, x, y) in [
            ("q", &a.q, &b.q),
            ("q_dot", &a.q_dot, &b.q_dot),
            ("q_ddot", &a.q_ddot, &b.q_ddot),
            ("z", &a.z, &b.z),
            ("z_dot", &a.z_dot, &b.z_dot),
            ("z_ddot", &a.z_ddot, &b.z_ddot),
            ("contact_x", &a.contact_x, &b.contact_x),
            ("contact_y", &a.contact_y, &b.contact_y),
            ("contact_force", &a.contact_force, &b.contact_force),
            (
                "deck_displacement",
                &a.deck_displacement,
                &b.deck_displacement,
            ),
            ("roughness", &a.roughness, &b.roughness),
            ("gap", &a.gap, &b.gap),
        ] {
            assert_eq!(bits(x), bits(y), "{what}: {name} at step {}", a.step);
        }
        assert_eq!(a.on_bridge, b.on_bridge, "{what}: on_bridge");
        assert_eq!(a.in_contact, b.in_contact, "{what}: in_contact");
    }

    /// The configs of the same-bits tests: every deck kind with segments, a
    /// beam without damping in the tyres, unilateral tyres that separate.
    pub const CASES: [(&str, &[&str]); 5] = [
        ("example1-case2.toml", &[]),
        ("bench-20modes-4axles.toml", &[]),
        ("example2.toml", &[]),
        ("three-span-two-lane.toml", &[]),
        ("liftoff-rough.toml", &[]),
    ];
}
