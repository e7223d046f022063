//! LAMMPS dump files (custom style) read as jam's frames
//! (docs/interop/lammps_analyze.md).
//!
//! A dump frame is converted to the same [`XyzFrame`] an extended-XYZ frame
//! gives, so `jam analyze` treats both alike:
//!
//! - **Box.** `ITEM: BOX BOUNDS xy xz yz pp pp pp` (the restricted triclinic
//!   box of a sheared LAMMPS run) or an orthogonal `ITEM: BOX BOUNDS pp pp pp`.
//!   `L` is `yhi - ylo` (the y bounds carry no tilt correction, so this is the
//!   box side LAMMPS used, bit for bit); the x extent, recovered from the
//!   bounds as `xhi_bound - max(0, xy) - (xlo_bound - min(0, xy))`, must equal
//!   it to `1e-12 L`. The Lees–Edwards offset is the tilt `xy` wrapped into
//!   `[0, L)`: the lattice spanned by `(L, 0)` and `(xy, L)` is jam's lattice
//!   at that offset.
//! - **Strain.** The offset fixes the strain only modulo 1: without
//!   [`DumpOptions::strain`] the strain is `offset / L`; with it, the given
//!   strain of each frame's timestep, checked against the tilt.
//! - **Atoms.** The columns the `ITEM: ATOMS` line names, in any order,
//!   extra columns ignored: positions from `x y`, else `xu yu`, else the
//!   scaled `xs ys`, else `xsu ysu`; the size from `diameter` or `radius`;
//!   velocities from `vx vy` when both are there; `id` optional (else line
//!   order). Ids are renumbered `0..N` in id order (LAMMPS counts from 1) and
//!   the particles sorted by id; positions are shifted to the box origin
//!   `(xlo, ylo)` and wrapped into jam's box. Species follow the diameter:
//!   the smallest is small, every other big; `type` is not needed (LAMMPS's
//!   numbered types name no size).
//! - **Refused**, with one line that names the line and why: a box that is
//!   not square, an `xz` or `yz` tilt, a box not periodic in x and y, a
//!   general triclinic box (`abc origin`), particles at different z (a z
//!   extent that matters), a diameter above `L/2` (the minimum image then
//!   fails, as for `jam run`), duplicate ids, missing position or size
//!   columns, and anything malformed.
//!
//! The atom count is never trusted for allocation.

use std::io::BufRead;

use glam::DVec2;
use thiserror::Error;

use crate::geometry::{LeesEdwardsBox, offset_for_strain, wrap_coordinate};
use crate::particles::{Particles, Species};
use crate::xyz::XyzFrame;

/// A dump that could not be read, or that jam's model cannot hold.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DumpError {
    /// Malformed content, or content jam's model cannot hold.
    #[error("line {line}: expected {expected}, found {found}")]
    Parse {
        /// 1-based line number in the file.
        line: usize,
        /// What the reader expected (and, for a refusal, why).
        expected: String,
        /// What it found (possibly shortened).
        found: String,
    },
    /// The underlying reader failed.
    #[error("i/o error: {0}")]
    Io(#[from] std::io::Error),
}

/// The strain of a frame as a linear function of its timestep,
/// `gamma = at_step_zero + per_step * timestep` (a LAMMPS run sheared by
/// `fix deform ... xy erate R` from strain `gamma_0` at step 0 with time
/// step `dt` has `per_step = R dt`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DumpStrain {
    /// Strain at timestep 0.
    pub at_step_zero: f64,
    /// Strain added per timestep.
    pub per_step: f64,
}

/// What a dump does not say and the caller may.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DumpOptions {
    /// The frames' strain; `None`: `offset / L`, in `[0, 1)`. A given strain
    /// must agree with the dump's tilt modulo `L` to `1e-9 L` (a GSD file's,
    /// stored in float32, to `1e-6 L`).
    pub strain: Option<DumpStrain>,
    /// The shear rate the velocities were taken at, stored in each frame's
    /// `shear_rate` (`jam analyze` subtracts the affine flow `u(y)` from
    /// them). 0, the default, takes the dump's velocities as the nonaffine
    /// ones: what LAMMPS's `fix brownian` stores when the flow is a remap.
    pub shear_rate: f64,
}

/// `true` when `head` (the first bytes of a file) is a LAMMPS dump: its
/// first line is an `ITEM:` line (`ITEM: TIMESTEP`, or `ITEM: UNITS` /
/// `ITEM: TIME` that `dump_modify units/time yes` put before it).
pub fn is_dump(head: &[u8]) -> bool {
    let start = head
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(head.len());
    head[start..].starts_with(b"ITEM:")
}

/// Read every frame of a dump.
///
/// # Errors
/// [`DumpError::Parse`] naming the line and what was expected (or why jam's
/// model cannot hold it); [`DumpError::Io`] when reading fails.
pub fn read_dump<R: BufRead>(r: R, options: &DumpOptions) -> Result<Vec<XyzFrame>, DumpError> {
    let mut reader = DumpReader::new(r, *options);
    let mut frames = Vec::new();
    while let Some(frame) = reader.next_frame()? {
        frames.push(frame);
    }
    Ok(frames)
}

fn parse_err(line: usize, expected: impl Into<String>, found: &str) -> DumpError {
    DumpError::Parse {
        line,
        expected: expected.into(),
        found: crate::text::shown(found),
    }
}

fn parse_f64(s: &str, line: usize, what: &str) -> Result<f64, DumpError> {
    crate::text::finite_f64(s)
        .ok_or_else(|| parse_err(line, format!("a finite number for {what}"), s))
}

/// The periodic box of one frame, in jam's terms.
#[derive(Clone, Copy, Debug)]
struct DumpBox {
    xlo: f64,
    ylo: f64,
    zlo: f64,
    lz: f64,
    length: f64,
    tilt: f64,
}

/// How the positions are given.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Coords {
    /// `x y` or `xu yu`: positions as they are.
    Plain,
    /// `xs ys` or `xsu ysu`: fractions of the box vectors.
    Scaled,
}

/// Which column gives the particle size.
#[derive(Clone, Copy, Debug)]
enum Size {
    Radius(usize),
    Diameter(usize),
}

/// Where each quantity sits on an atom line.
#[derive(Debug)]
struct Columns {
    total: usize,
    id: Option<usize>,
    x: usize,
    y: usize,
    z: Option<usize>,
    coords: Coords,
    size: Size,
    velocity: Option<(usize, usize)>,
}

/// The position triples in the order they are taken: wrapped, unwrapped,
/// scaled, scaled unwrapped.
const POSITIONS: [([&str; 3], Coords); 4] = [
    (["x", "y", "z"], Coords::Plain),
    (["xu", "yu", "zu"], Coords::Plain),
    (["xs", "ys", "zs"], Coords::Scaled),
    (["xsu", "ysu", "zsu"], Coords::Scaled),
];

fn parse_columns(names: &[&str], line: usize, spec: &str) -> Result<Columns, DumpError> {
    let col = |n: &str| names.iter().position(|c| *c == n);
    let (x, y, z, coords) = POSITIONS
        .iter()
        .find_map(|([x, y, z], kind)| Some((col(x)?, col(y)?, col(z), *kind)))
        .ok_or_else(|| {
            parse_err(
                line,
                "position columns x y (or xu yu, xs ys, xsu ysu) in ITEM: ATOMS",
                spec,
            )
        })?;
    let size = match (col("diameter"), col("radius")) {
        (Some(c), _) => Size::Diameter(c),
        (None, Some(c)) => Size::Radius(c),
        (None, None) => {
            return Err(parse_err(
                line,
                "a diameter or radius column in ITEM: ATOMS (LAMMPS types name no size)",
                spec,
            ));
        }
    };
    Ok(Columns {
        total: names.len(),
        id: col("id"),
        x,
        y,
        z,
        coords,
        size,
        velocity: col("vx").zip(col("vy")),
    })
}

/// One atom line, parsed.
struct Atom {
    id: Option<i64>,
    pos: DVec2,
    z: Option<f64>,
    diameter: f64,
    velocity: Option<DVec2>,
    line: usize,
}

fn parse_atom(text: &str, line: usize, cols: &Columns, bx: &DumpBox) -> Result<Atom, DumpError> {
    let tokens: Vec<&str> = text.split_whitespace().collect();
    if tokens.len() != cols.total {
        return Err(parse_err(
            line,
            format!("{} columns as ITEM: ATOMS names", cols.total),
            text,
        ));
    }
    let num = |c: usize, what: &str| parse_f64(tokens[c], line, what);
    let (a, b) = (num(cols.x, "x")?, num(cols.y, "y")?);
    let c = cols.z.map(|c| num(c, "z")).transpose()?;
    // Scaled: r = lo + s_x a + s_y b + s_z c with a = (L, 0, 0),
    // b = (xy, L, 0), c = (0, 0, lz) (xz = yz = 0 here).
    let (pos, z) = match cols.coords {
        Coords::Plain => (DVec2::new(a - bx.xlo, b - bx.ylo), c),
        Coords::Scaled => (
            DVec2::new(a * bx.length + b * bx.tilt, b * bx.length),
            c.map(|s| bx.zlo + s * bx.lz),
        ),
    };
    let (diameter, size_col) = match cols.size {
        Size::Diameter(k) => (num(k, "diameter")?, k),
        Size::Radius(k) => (2.0 * num(k, "radius")?, k),
    };
    if diameter <= 0.0 {
        return Err(parse_err(
            line,
            "a positive diameter or radius",
            tokens[size_col],
        ));
    }
    let id = cols
        .id
        .map(|k| {
            tokens[k]
                .parse::<i64>()
                .map_err(|_| parse_err(line, "an integer atom id", tokens[k]))
        })
        .transpose()?;
    let velocity = cols
        .velocity
        .map(|(i, j)| Ok::<_, DumpError>(DVec2::new(num(i, "vx")?, num(j, "vy")?)))
        .transpose()?;
    Ok(Atom {
        id,
        pos,
        z,
        diameter,
        velocity,
        line,
    })
}

/// Distance between `x` and `y` on the circle of circumference `l`.
fn circular_distance(x: f64, y: f64, l: f64) -> f64 {
    let d = (wrap_coordinate(x, l) - wrap_coordinate(y, l)).abs();
    d.min(l - d)
}

/// Streaming reader of dump frames, one at a time.
pub struct DumpReader<R> {
    inner: R,
    options: DumpOptions,
    line_no: usize,
    buf: String,
}

/// The `ITEM:` lines of one frame before its atoms.
struct FrameHead {
    timestep: u64,
    time: Option<f64>,
    n: usize,
    /// Line number of the atom count.
    n_line: usize,
    bx: DumpBox,
    /// Line number of `ITEM: BOX BOUNDS`.
    box_line: usize,
}

impl<R: BufRead> DumpReader<R> {
    /// A reader over `inner` that completes each frame with `options`.
    pub fn new(inner: R, options: DumpOptions) -> Self {
        Self {
            inner,
            options,
            line_no: 0,
            buf: String::new(),
        }
    }

    /// The next line with its number, or `None` at the end of the input.
    fn next_line(&mut self) -> Result<Option<(usize, String)>, DumpError> {
        self.buf.clear();
        if self.inner.read_line(&mut self.buf)? == 0 {
            return Ok(None);
        }
        self.line_no += 1;
        Ok(Some((
            self.line_no,
            self.buf.trim_end_matches(['\n', '\r']).to_string(),
        )))
    }

    /// The next line, which must be there: `what` names it in the error.
    fn expect_line(&mut self, what: &str) -> Result<(usize, String), DumpError> {
        let line = self.line_no + 1;
        self.next_line()?
            .ok_or_else(|| parse_err(line, what, "end of file"))
    }

    /// The next `ITEM:` line, skipping blank lines; `None` at the end.
    fn next_item(&mut self) -> Result<Option<(usize, String)>, DumpError> {
        loop {
            match self.next_line()? {
                None => return Ok(None),
                Some((_, l)) if l.trim().is_empty() => continue,
                Some((n, l)) => {
                    return match l.trim().strip_prefix("ITEM:") {
                        Some(rest) => Ok(Some((n, rest.trim().to_string()))),
                        None => Err(parse_err(n, "an ITEM: line", &l)),
                    };
                }
            }
        }
    }

    fn value_line<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, DumpError> {
        let (n, l) = self.expect_line(what)?;
        l.trim().parse().map_err(|_| parse_err(n, what, &l))
    }

    /// The box lines after `ITEM: BOX BOUNDS <rest>` at line `line`.
    fn read_box(&mut self, rest: &str, line: usize) -> Result<DumpBox, DumpError> {
        let words: Vec<&str> = rest.split_whitespace().collect();
        let (tilted, flags) = match words[..] {
            ["xy", "xz", "yz", ref f @ ..] => (true, f),
            ["abc", "origin", ..] => {
                return Err(parse_err(
                    line,
                    "a restricted triclinic box (xy xz yz; dump_modify triclinic/general no): jam's box has a1 along x",
                    rest,
                ));
            }
            ref f => (false, f),
        };
        let periodic_xy = matches!(flags, [x, y, _] if *x == "pp" && *y == "pp");
        if flags.len() != 3 || !periodic_xy {
            return Err(parse_err(
                line,
                "boundary flags pp pp and a z flag (jam's box is periodic in x and y)",
                rest,
            ));
        }
        let mut rows = [[0.0; 3]; 3];
        for (row, axis) in rows.iter_mut().zip(["x", "y", "z"]) {
            let what = if tilted {
                format!("{axis}lo_bound {axis}hi_bound tilt")
            } else {
                format!("{axis}lo {axis}hi")
            };
            let (n, l) = self.expect_line(&what)?;
            let v: Vec<f64> = l
                .split_whitespace()
                .map(|t| parse_f64(t, n, &what))
                .collect::<Result<_, _>>()?;
            match (tilted, &v[..]) {
                (true, [lo, hi, t]) => *row = [*lo, *hi, *t],
                (false, [lo, hi]) => *row = [*lo, *hi, 0.0],
                _ => return Err(parse_err(n, format!("the numbers {what}"), &l)),
            }
        }
        let [[xlo_b, xhi_b, xy], [ylo, yhi, xz], [zlo, zhi, yz]] = rows;
        if xz != 0.0 || yz != 0.0 {
            return Err(parse_err(
                line + 2 + usize::from(yz != 0.0 && xz == 0.0),
                "tilts xz = yz = 0 (jam's disks live in the xy plane, sheared along x)",
                &format!("xz = {xz}, yz = {yz}"),
            ));
        }
        // xlo_bound = xlo + min(0, xy), xhi_bound = xhi + max(0, xy).
        let (xlo, xhi) = (xlo_b - xy.min(0.0), xhi_b - xy.max(0.0));
        let length = yhi - ylo;
        if length <= 0.0 {
            return Err(parse_err(
                line + 2,
                "ylo below yhi",
                &format!("{ylo} {yhi}"),
            ));
        }
        let lx = xhi - xlo;
        if (lx - length).abs() > 1e-12 * length {
            return Err(parse_err(
                line + 1,
                format!(
                    "a square box, x extent equal to the y extent {length} (jam's box is square)"
                ),
                &format!("x extent {lx}"),
            ));
        }
        Ok(DumpBox {
            xlo,
            ylo,
            zlo,
            lz: zhi - zlo,
            length,
            tilt: xy,
        })
    }

    /// The items before the atoms: `UNITS` and `TIME` (optional),
    /// `TIMESTEP`, `NUMBER OF ATOMS`, `BOX BOUNDS`, then the `ATOMS` line,
    /// whose column names are returned; `None` at the end of the input.
    fn read_head(&mut self) -> Result<Option<(FrameHead, Columns)>, DumpError> {
        let (mut timestep, mut time, mut n, mut bx) = (None, None, None, None);
        loop {
            let Some((line, item)) = self.next_item()? else {
                return match (timestep, n, bx) {
                    (None, None, None) => Ok(None),
                    _ => Err(parse_err(
                        self.line_no + 1,
                        "ITEM: ATOMS and the atom lines",
                        "end of file",
                    )),
                };
            };
            match item.as_str() {
                "UNITS" => {
                    self.expect_line("the unit style")?;
                }
                "TIME" => time = Some(self.value_line::<f64>("the time (a number)")?),
                "TIMESTEP" => {
                    timestep = Some(self.value_line::<u64>("the timestep (an integer)")?);
                }
                "NUMBER OF ATOMS" => {
                    let count = self.value_line::<usize>("the number of atoms (an integer)")?;
                    n = Some((count, self.line_no));
                }
                s if s.starts_with("BOX BOUNDS") => {
                    bx = Some((self.read_box(&s["BOX BOUNDS".len()..], line)?, line));
                }
                s if s == "ATOMS" || s.starts_with("ATOMS ") => {
                    let missing = |what: &str| {
                        parse_err(line, format!("ITEM: {what} before ITEM: ATOMS"), &item)
                    };
                    let timestep = timestep.ok_or_else(|| missing("TIMESTEP"))?;
                    let (n, n_line) = n.ok_or_else(|| missing("NUMBER OF ATOMS"))?;
                    let (bx, box_line) = bx.ok_or_else(|| missing("BOX BOUNDS"))?;
                    let names: Vec<&str> = s["ATOMS".len()..].split_whitespace().collect();
                    let cols = parse_columns(&names, line, &item)?;
                    let head = FrameHead {
                        timestep,
                        time,
                        n,
                        n_line,
                        bx,
                        box_line,
                    };
                    return Ok(Some((head, cols)));
                }
                _ => {
                    return Err(parse_err(
                        line,
                        "ITEM: TIMESTEP, NUMBER OF ATOMS, BOX BOUNDS or ATOMS (a dump of style custom)",
                        &format!("ITEM: {item}"),
                    ));
                }
            }
        }
    }

    /// The strain and offset of a frame (see [`DumpOptions::strain`]).
    fn strain(&self, head: &FrameHead) -> Result<(f64, f64), DumpError> {
        strain_of_tilt(
            head.bx.length,
            head.bx.tilt,
            head.timestep,
            &self.options,
            1e-9,
        )
        .map_err(|(expected, found)| parse_err(head.box_line, expected, &found))
    }

    /// The atom lines, as atoms sorted by id.
    fn read_atoms(&mut self, head: &FrameHead, cols: &Columns) -> Result<Vec<Atom>, DumpError> {
        let mut atoms = Vec::with_capacity(head.n.min(1 << 16));
        for k in 0..head.n {
            let (line, text) = self.expect_line(&format!("atom line {} of {}", k + 1, head.n))?;
            if text.trim_start().starts_with("ITEM:") {
                return Err(parse_err(
                    line,
                    format!("atom line {} of {}", k + 1, head.n),
                    &text,
                ));
            }
            atoms.push(parse_atom(&text, line, cols, &head.bx)?);
        }
        if atoms.is_empty() {
            return Err(parse_err(head.n_line, "at least one atom", "0"));
        }
        if cols.id.is_some() {
            atoms.sort_by_key(|a| a.id);
            if let Some(w) = atoms.windows(2).find(|w| w[0].id == w[1].id) {
                return Err(parse_err(
                    w[1].line,
                    "a unique atom id",
                    &format!(
                        "id {} again (first at line {})",
                        w[1].id.unwrap_or(0),
                        w[0].line
                    ),
                ));
            }
        }
        Ok(atoms)
    }

    /// The next frame, or `None` at the end of the input.
    ///
    /// # Errors
    /// [`DumpError::Parse`] naming the line and what was expected, or why
    /// jam's model cannot hold what is there; [`DumpError::Io`].
    pub fn next_frame(&mut self) -> Result<Option<XyzFrame>, DumpError> {
        let Some((head, cols)) = self.read_head()? else {
            return Ok(None);
        };
        let (strain, offset) = self.strain(&head)?;
        let atoms = self.read_atoms(&head, &cols)?;
        let l = head.bx.length;
        check_plane(&atoms, l)?;
        let foreign: Vec<ForeignParticle> = atoms
            .iter()
            .map(|a| ForeignParticle {
                pos: a.pos,
                diameter: a.diameter,
                velocity: a.velocity,
            })
            .collect();
        let frame = FrameHeader {
            length: l,
            strain,
            offset,
            shear_rate: self.options.shear_rate,
            time: head.time.unwrap_or(0.0),
            step: head.timestep,
        };
        foreign_frame(&frame, &foreign)
            .map_err(|(k, expected, found)| parse_err(atoms[k].line, expected, &found))
            .map(Some)
    }
}

/// The strain and Lees–Edwards offset of a frame of another code from its
/// box tilt `xy` and timestep (see [`DumpOptions::strain`]); a given strain
/// must give the tilt modulo `L` to `tolerance L` (the precision the file
/// stores the box in). The error is (what was expected, what was found).
pub(crate) fn strain_of_tilt(
    l: f64,
    tilt: f64,
    timestep: u64,
    options: &DumpOptions,
    tolerance: f64,
) -> Result<(f64, f64), (String, String)> {
    let Some(s) = options.strain else {
        let strain = wrap_coordinate(tilt, l) / l;
        return Ok((strain, offset_for_strain(l, strain)));
    };
    let strain = s.at_step_zero + s.per_step * timestep as f64;
    let offset = offset_for_strain(l, strain);
    if !strain.is_finite() || circular_distance(tilt, offset, l) > tolerance * l {
        return Err((
            format!(
                "a tilt xy equal modulo L to the offset of the given strain {strain} at timestep {timestep} (L * frac(strain) = {offset})"
            ),
            format!("xy = {tilt}"),
        ));
    }
    Ok((strain, offset))
}

/// What a frame of another code says besides its particles.
pub(crate) struct FrameHeader {
    pub length: f64,
    pub strain: f64,
    pub offset: f64,
    pub shear_rate: f64,
    pub time: f64,
    pub step: u64,
}

/// One particle of another code's frame, in id order, in the frame's box
/// coordinates (not yet wrapped).
pub(crate) struct ForeignParticle {
    pub pos: DVec2,
    pub diameter: f64,
    pub velocity: Option<DVec2>,
}

/// jam's frame from another code's particles: positions wrapped into jam's
/// box, ids `0..N` in the given order, species by diameter (the smallest is
/// small, every other big: other codes' types name no size), full
/// velocities carried across the Lees–Edwards boundary. Refuses a diameter
/// above `L/2`, where the minimum image fails (as `jam run` does); the
/// error is (index of the particle, expected, found).
pub(crate) fn foreign_frame(
    head: &FrameHeader,
    atoms: &[ForeignParticle],
) -> Result<XyzFrame, (usize, String, String)> {
    let l = head.length;
    let half = 0.5 * l;
    if let Some(k) = atoms.iter().position(|a| a.diameter > half) {
        return Err((
            k,
            format!(
                "a diameter at most L/2 = {half} (beyond it a pair can touch through two images and jam's minimum image fails)"
            ),
            format!("diameter {}", atoms[k].diameter),
        ));
    }
    let bx = LeesEdwardsBox::new(l, head.strain);
    let d_min = atoms
        .iter()
        .map(|a| a.diameter)
        .fold(f64::INFINITY, f64::min);
    let rate = head.shear_rate;
    let mut particles = Particles::default();
    let with_velocity = atoms.first().is_some_and(|a| a.velocity.is_some());
    let mut velocity = with_velocity.then(|| Vec::with_capacity(atoms.len()));
    for (k, a) in atoms.iter().enumerate() {
        let q = bx.wrap(a.pos);
        particles.pos.push(q);
        particles.diameter.push(a.diameter);
        particles.species.push(if a.diameter <= d_min {
            Species::Small
        } else {
            Species::Big
        });
        particles.id.push(u32::try_from(k).map_err(|_| {
            (
                k,
                "at most 2^32 particles".to_string(),
                atoms.len().to_string(),
            )
        })?);
        if let (Some(v), Some(w)) = (velocity.as_mut(), a.velocity) {
            // Through the top (bottom) the full velocity loses (gains)
            // gammadot L, the Lees–Edwards image of the flow.
            let images = ((a.pos.y - q.y) / l).round();
            v.push(DVec2::new(w.x - images * rate * l, w.y));
        }
    }
    let phi = particles.packing_fraction(l);
    Ok(XyzFrame {
        length: l,
        strain: head.strain,
        lees_edwards_offset: head.offset,
        shear_rate: rate,
        time: head.time,
        step: head.step,
        phi,
        particles,
        velocity,
    })
}

/// Every atom at the same z, to `1e-9 L`: a spread in z is a 3D packing,
/// which jam's disks in a plane cannot hold.
fn check_plane(atoms: &[Atom], l: f64) -> Result<(), DumpError> {
    let Some(z0) = atoms.first().and_then(|a| a.z) else {
        return Ok(());
    };
    match atoms
        .iter()
        .find(|a| a.z.is_some_and(|z| (z - z0).abs() > 1e-9 * l))
    {
        Some(a) => Err(parse_err(
            a.line,
            format!(
                "every atom at the z of the first, {z0} (jam's disks live in a plane; this is a 3D packing)"
            ),
            &format!("z = {}", a.z.unwrap_or(z0)),
        )),
        None => Ok(()),
    }
}
