//! What the frame readers (extended XYZ, LAMMPS dumps) share when they
//! turn a line into numbers or into an error message.

/// The found text as an error shows it: at most 60 characters, `nothing`
/// for an empty one.
pub(crate) fn shown(found: &str) -> String {
    let found: String = found.chars().take(60).collect();
    if found.is_empty() {
        "nothing".into()
    } else {
        found
    }
}

/// `s` as a finite number (`None` for text, NaN or an infinity).
pub(crate) fn finite_f64(s: &str) -> Option<f64> {
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}
