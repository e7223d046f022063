//! `jam analyze`: statics of frames written by jam or other programs, and
//! pooled correlations of frames with velocities. A file is an extended-XYZ
//! file or a LAMMPS dump, told apart by its content
//! (docs/interop/lammps_analyze.md).

use std::io::BufReader;
use std::path::{Path, PathBuf};

use glam::DVec2;
use jam_core::XyzFrame;
use jam_observables::Statics;
use jam_run::analysis::FrameCorrelations;
use serde_json::{Value, json};

use jam_run::files::write_atomic;

/// Options of `jam analyze`.
pub struct AnalyzeArgs {
    /// Input files.
    pub files: Vec<PathBuf>,
    /// JSON instead of CSV.
    pub json: bool,
    /// Line correlations.
    pub corr: bool,
    /// Window correlations.
    pub windows: bool,
    /// Grid box side.
    pub grid_h: f64,
    /// Window centres per side.
    pub centres: usize,
    /// Output directory for corr.csv / windows.csv.
    pub out: Option<PathBuf>,
    /// What LAMMPS dumps and GSD files do not say (strain, rate).
    pub dump: jam_core::lammps::DumpOptions,
}

const COLUMNS: [&str; 11] = [
    "file", "frame", "E", "p", "P_xx", "P_yy", "P_xy", "sigma", "z", "z_nr", "rattlers",
];

/// Statics of one frame: [`jam_run::analysis::frame_statics`].
fn statics_of(frame: &XyzFrame) -> Result<(Statics, Vec<DVec2>), String> {
    jam_run::analysis::frame_statics(frame)
}

/// The frames of one file: [`jam_run::analysis::read_stored_frames_with`]
/// (a LAMMPS dump when it starts with an `ITEM:` line, a GSD file when it
/// starts with GSD's magic number, extended XYZ otherwise).
fn read_file(path: &Path, dump: &jam_core::lammps::DumpOptions) -> Result<Vec<XyzFrame>, String> {
    use jam_run::analysis::{StoredFramesError as E, read_stored_frames_with};
    let file =
        std::fs::File::open(path).map_err(|e| format!("cannot open {}: {e}", path.display()))?;
    let frames = read_stored_frames_with(BufReader::new(file), dump).map_err(|e| match e {
        E::Io(e) => format!("cannot read {}: {e}", path.display()),
        E::Dump(e) => format!("{} (LAMMPS dump): {e}", path.display()),
        E::Gsd(e) => format!("{} (GSD): {e}", path.display()),
        e => format!("{}: {e}", path.display()),
    })?;
    if frames.is_empty() {
        return Err(format!("{} holds no frame", path.display()));
    }
    Ok(frames)
}

/// Run the analysis, printing the statics table to stdout.
pub fn analyze(args: &AnalyzeArgs) -> Result<String, String> {
    let mut rows: Vec<Value> = Vec::new();
    let mut pooled = FrameCorrelations::new(args.grid_h, args.centres, args.corr, args.windows)?;
    for path in &args.files {
        let frames = read_file(path, &args.dump)?;
        for (k, frame) in frames.iter().enumerate() {
            let (s, _) =
                statics_of(frame).map_err(|e| format!("{} frame {k}: {e}", path.display()))?;
            rows.push(json!({
                "file": path.display().to_string(), "frame": k,
                "E": s.energy, "p": s.pressure,
                "P_xx": s.pressure_tensor[0][0], "P_yy": s.pressure_tensor[1][1], "P_xy": s.pressure_tensor[0][1],
                "sigma": s.shear_stress, "z": s.z, "z_nr": s.z_nr, "rattlers": s.rattlers,
            }));
            if args.corr || args.windows {
                pooled.add(frame)?;
            }
        }
    }
    if args.corr || args.windows {
        if pooled.frames() == 0 {
            return Err(
                "--corr/--windows need frames with velocities (a velo column, or vx vy in a LAMMPS dump)"
                    .into(),
            );
        }
        let out = args.out.clone().unwrap_or_else(|| PathBuf::from("."));
        std::fs::create_dir_all(&out)
            .map_err(|e| format!("cannot create {}: {e}", out.display()))?;
        if args.corr {
            let r = pooled.line()?;
            write_atomic(&Path::new(&out).join("corr.csv"), |w| r.to_csv(w))?;
        }
        if args.windows {
            let r = pooled.windows()?;
            write_atomic(&Path::new(&out).join("windows.csv"), |w| r.to_csv(w))?;
        }
    }
    if args.json {
        return serde_json::to_string_pretty(&Value::Array(rows)).map_err(|e| e.to_string());
    }
    let mut out = COLUMNS.join(",");
    out.push('\n');
    for r in &rows {
        let cells: Vec<String> = COLUMNS
            .iter()
            .map(|c| match &r[*c] {
                Value::String(s) => s.clone(),
                v => v.to_string(),
            })
            .collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    fn args(files: Vec<PathBuf>) -> AnalyzeArgs {
        AnalyzeArgs {
            files,
            json: true,
            corr: false,
            windows: false,
            grid_h: 1.0,
            centres: 2,
            out: None,
            dump: jam_core::lammps::DumpOptions::default(),
        }
    }

    /// A diameter above L/2 is refused with one line, as `jam run` refuses
    /// it, instead of statics computed through an ambiguous minimum image.
    #[test]
    fn a_diameter_above_half_the_box_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.xyz");
        let text = "2\nLattice=\"5 0 0 1 5 0 0 0 1\" Properties=pos:R:3:diameter:R:1\n1 1 0 1\n3 3 0 2.6\n";
        std::fs::write(&path, text).unwrap();
        let e = analyze(&args(vec![path.clone()])).unwrap_err();
        assert!(!e.contains('\n'), "{e}");
        assert!(
            e.starts_with(&format!(
                "{}: line 4: expected a diameter at most L/2 = 2.5",
                path.display()
            )),
            "{e}"
        );
        assert!(e.ends_with("found diameter 2.6"), "{e}");
        // At L = 2 d_max exactly it is analysed.
        std::fs::write(&path, text.replace("2.6", "2.5")).unwrap();
        assert!(analyze(&args(vec![path])).is_ok());
    }

    /// A frame made without the reader meets the same refusal.
    #[test]
    fn statics_refuse_a_box_below_two_diameters() {
        let p = jam_core::Particles {
            pos: vec![DVec2::new(1.0, 1.0), DVec2::new(3.0, 3.0)],
            diameter: vec![1.0, 2.6],
            species: vec![jam_core::Species::Small, jam_core::Species::Big],
            id: vec![0, 1],
        };
        let e = statics_of(&XyzFrame::new(p, 5.0, 0.2)).unwrap_err();
        assert!(e.contains("smaller than two largest diameters"), "{e}");
    }
}
