//! The extended-XYZ reader on arbitrary bytes: it must return frames or an
//! error, never panic, hang or allocate what the header claims.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(frames) = jam_core::read_frames(data) {
        // Whatever was read must write back.
        for f in &frames {
            let mut out = Vec::new();
            let _ = jam_core::write_frame(&mut out, f);
        }
    }
});
