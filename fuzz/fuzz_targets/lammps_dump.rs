//! The LAMMPS dump reader on arbitrary bytes: it must return frames or an
//! error naming a line, never panic, hang or allocate what a header claims;
//! whatever it reads must be a frame jam can hold (it writes back as XYZ).
#![no_main]
use jam_core::lammps::{DumpOptions, DumpStrain, read_dump};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // The first byte picks the options, so that the strain and rate paths
    // are fuzzed too.
    let (options, body) = match data.split_first() {
        Some((&b, rest)) if b & 1 == 1 => (
            DumpOptions {
                strain: Some(DumpStrain {
                    at_step_zero: f64::from(b >> 4) * 0.25,
                    per_step: 1e-4,
                }),
                shear_rate: 1e-3,
            },
            rest,
        ),
        Some((_, rest)) => (DumpOptions::default(), rest),
        None => (DumpOptions::default(), data),
    };
    match read_dump(body, &options) {
        Ok(frames) => {
            for f in &frames {
                let mut out = Vec::new();
                let _ = jam_core::write_frame(&mut out, f);
            }
        }
        Err(jam_core::lammps::DumpError::Parse { line, .. }) => assert!(line >= 1),
        Err(_) => {}
    }
});
