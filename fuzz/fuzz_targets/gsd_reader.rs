//! The GSD reader on arbitrary bytes: it must return frames or an error
//! naming a byte, never panic, hang or allocate what an index entry claims
//! (every size is checked against the file's length first).
#![no_main]
use std::io::Cursor;

use jam_core::gsd::read_gsd;
use jam_core::lammps::DumpOptions;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(frames) = read_gsd(Cursor::new(data), &DumpOptions::default()) {
        for f in &frames {
            let mut out = Vec::new();
            let _ = jam_core::write_frame(&mut out, f);
        }
    }
});
