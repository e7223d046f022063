//! The CSV input of `jam fit` on arbitrary text, then the fits themselves:
//! errors are fine, panics and NaN parameters reported as fine are not.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(t) = jam_fit::read_table(text, "g") else { return };
    let l = t.x.iter().copied().fold(0.0f64, f64::max) * 2.0 + 1.0;
    if let Ok(o) = jam_fit::fit_protocol(&t.x, &t.y, t.sigma.as_deref(), l) {
        if o.exp2.status.is_ok() {
            assert!(o.exp2.params.xi.is_finite() && o.exp2.params.ell.is_finite());
        }
    }
    let _ = jam_fit::fit_power(&t.x, &t.y, t.sigma.as_deref());
});
