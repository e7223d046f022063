//! Extended-XYZ frames exactly as docs/model.md ("Extended XYZ").
//!
//! Writing: the Lees–Edwards box of side `L` at offset `delta` is the
//! periodic cell `a1 = (L, 0, 0)`, `a2 = (t, L, 0)`, `a3 = (0, 0, 1)` with the
//! tilt `t` = `delta` wrapped into `[-L/2, L/2)`; species go in a `type`
//! column (`small`, `big`, names no tool takes for elements) and a `type_id`
//! column (0, 1); velocities in `velo` (the name OVITO maps) and `momenta`
//! (the name ASE maps, unit mass). Floats use Rust's shortest round-trip
//! formatting, so reading a frame back gives the same bits.
//!
//! Reading parses `Properties` generally: columns in any order, extra
//! columns (from ASE, OVITO, LAMMPS) ignored, velocities optional, `radius`
//! or `diameter` accepted, species and ids optional (species then follow
//! from the diameters, ids from the order). Any tilt is accepted and reduced
//! to the offset in `[0, L)`; a cell or a packing jam's model cannot hold is
//! refused with one line that says why. Old jam files (orthogonal `Lattice`,
//! `species` S/B) read as before.

use std::io::{BufRead, Write};

use glam::DVec2;
use thiserror::Error;

use crate::geometry::{LeesEdwardsBox, offset_for_strain, wrap_coordinate};
use crate::particles::{Particles, Species};

/// A reading or writing error; reading errors name the 1-based line number
/// and what was expected there.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum XyzError {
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
    /// A value to be written is NaN or infinite (it could not be read back).
    #[error("cannot write a non-finite {what}")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
    },
    /// The underlying reader or writer failed.
    #[error("i/o error: {0}")]
    Io(#[from] std::io::Error),
}

/// One frame: the configuration, its box and the run state it was taken at.
#[derive(Clone, Debug, PartialEq)]
pub struct XyzFrame {
    /// Box side `L`.
    pub length: f64,
    /// Strain `gamma`.
    pub strain: f64,
    /// Lees–Edwards offset `delta` in `[0, L)` (consistent with `strain`).
    pub lees_edwards_offset: f64,
    /// Shear rate `gammadot` the frame was sheared at (0 when unknown).
    pub shear_rate: f64,
    /// Time `t` (units of `t0`).
    pub time: f64,
    /// Integer step count.
    pub step: u64,
    /// Packing fraction `phi`.
    pub phi: f64,
    /// Particles (positions wrapped into the box when written).
    pub particles: Particles,
    /// Full velocities `v = u(y) + dv`, when the frame carries them.
    pub velocity: Option<Vec<DVec2>>,
}

impl XyzFrame {
    /// A frame of `particles` in a box of side `length` at `strain`, with the
    /// offset computed from the strain, `phi` from the diameters, no velocities.
    pub fn new(particles: Particles, length: f64, strain: f64) -> Self {
        let phi = particles.packing_fraction(length);
        Self {
            length,
            strain,
            lees_edwards_offset: offset_for_strain(length, strain),
            shear_rate: 0.0,
            time: 0.0,
            step: 0,
            phi,
            particles,
            velocity: None,
        }
    }
}

/// The Lattice tilt `a2.x` of the offset `delta` in `[0, L)`: `delta`
/// wrapped into `[-L/2, L/2)`, the range LAMMPS accepts for its `xy` tilt.
/// `delta - L` is exact there (Sterbenz), so reading back recovers `delta`.
fn lattice_tilt(length: f64, delta: f64) -> f64 {
    if delta >= 0.5 * length {
        delta - length
    } else {
        delta
    }
}

/// Refuse anything that could not be read back: non-finite numbers, a
/// non-positive side, a velocity list of the wrong length.
fn check_writable(frame: &XyzFrame) -> Result<(), XyzError> {
    let p = &frame.particles;
    let finite = |what, ok: bool| {
        if ok {
            Ok(())
        } else {
            Err(XyzError::NonFinite { what })
        }
    };
    finite("box length", frame.length.is_finite() && frame.length > 0.0)?;
    finite("strain", frame.strain.is_finite())?;
    finite("shear rate", frame.shear_rate.is_finite())?;
    finite("time", frame.time.is_finite())?;
    finite("phi", frame.phi.is_finite())?;
    finite("position", p.pos.iter().all(|q| q.is_finite()))?;
    finite("diameter", p.diameter.iter().all(|d| d.is_finite()))?;
    if let Some(v) = &frame.velocity {
        finite(
            "velocity",
            v.iter().all(|q| q.is_finite()) && v.len() == p.len(),
        )?;
    }
    Ok(())
}

/// Write one frame. Positions are wrapped into `[0, L)^2` as written.
///
/// ```text
/// N
/// Lattice="L 0 0 t L 0 0 0 1" Properties=id:I:1:type:S:1:type_id:I:1:pos:R:3:radius:R:1:velo:R:3:momenta:R:3 pbc="T T F" strain=G lees_edwards_offset=D shear_rate=R time=T step=S phi=P
/// id small|big 0|1 x y 0 radius vx vy 0 vx vy 0
/// ```
///
/// `t` is the offset wrapped into `[-L/2, L/2)`; the velocity columns only
/// when the frame has velocities.
///
/// # Errors
/// [`XyzError::NonFinite`] for a NaN or infinite value (nothing is written);
/// [`XyzError::Io`] when writing fails.
pub fn write_frame<W: Write>(w: &mut W, frame: &XyzFrame) -> Result<(), XyzError> {
    check_writable(frame)?;
    let p = &frame.particles;
    let n = p.len();
    let l = frame.length;
    let bx = LeesEdwardsBox::new(l, frame.strain);
    let tilt = lattice_tilt(l, bx.lees_edwards_offset());
    writeln!(w, "{n}")?;
    let props = if frame.velocity.is_some() {
        "id:I:1:type:S:1:type_id:I:1:pos:R:3:radius:R:1:velo:R:3:momenta:R:3"
    } else {
        "id:I:1:type:S:1:type_id:I:1:pos:R:3:radius:R:1"
    };
    writeln!(
        w,
        "Lattice=\"{l:?} 0 0 {tilt:?} {l:?} 0 0 0 1\" Properties={props} pbc=\"T T F\" strain={:?} lees_edwards_offset={:?} shear_rate={:?} time={:?} step={} phi={:?}",
        frame.strain,
        frame.lees_edwards_offset,
        frame.shear_rate,
        frame.time,
        frame.step,
        frame.phi
    )?;
    for i in 0..n {
        let q = bx.wrap(p.pos[i]);
        let s = p.species[i];
        write!(
            w,
            "{} {} {} {:?} {:?} 0 {:?}",
            p.id[i],
            s.name(),
            s as u8,
            q.x,
            q.y,
            0.5 * p.diameter[i]
        )?;
        if let Some(v) = &frame.velocity {
            // `velo` for OVITO and jam, `momenta` for ASE (mass 1).
            let (vx, vy) = (v[i].x, v[i].y);
            write!(w, " {vx:?} {vy:?} 0 {vx:?} {vy:?} 0")?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Read every frame of a (possibly multi-frame) file.
///
/// # Errors
/// [`XyzError::Parse`] naming the line and what was expected.
pub fn read_frames<R: BufRead>(r: R) -> Result<Vec<XyzFrame>, XyzError> {
    let mut reader = XyzReader::new(r);
    let mut frames = Vec::new();
    while let Some(frame) = reader.next_frame()? {
        frames.push(frame);
    }
    Ok(frames)
}

/// Streaming reader of frames, one at a time.
pub struct XyzReader<R> {
    inner: R,
    line_no: usize,
    buf: String,
}

fn parse_err(line: usize, expected: impl Into<String>, found: &str) -> XyzError {
    XyzError::Parse {
        line,
        expected: expected.into(),
        found: crate::text::shown(found),
    }
}

fn parse_f64(s: &str, line: usize, what: &str) -> Result<f64, XyzError> {
    crate::text::finite_f64(s)
        .ok_or_else(|| parse_err(line, format!("a finite number for {what}"), s))
}

/// Which column gives the particle size.
#[derive(Clone, Copy, Debug)]
enum Size {
    Radius(usize),
    Diameter(usize),
}

/// Where each quantity sits among the columns of a particle line.
#[derive(Debug)]
struct Columns {
    total: usize,
    id: Option<usize>,
    /// String species columns (`type`, `species`, `type_name`), file order.
    names: Vec<usize>,
    /// The numeric `type_id` column (0 small, 1 big).
    type_id: Option<usize>,
    pos: usize,
    size: Size,
    velo: Option<usize>,
}

fn parse_properties(spec: &str, line: usize) -> Result<Columns, XyzError> {
    let fields: Vec<&str> = spec.split(':').collect();
    if !fields.len().is_multiple_of(3) || fields.is_empty() {
        return Err(parse_err(
            line,
            "Properties as name:type:count triples",
            spec,
        ));
    }
    let (mut total, mut id, mut type_id, mut pos, mut radius, mut diameter, mut velo) =
        (0, None, None, None, None, None, None);
    let mut names = Vec::new();
    for t in fields.chunks(3) {
        let (name, kind, count) = (t[0], t[1], t[2]);
        let count: usize = count
            .parse()
            .ok()
            .filter(|c| (1..=64).contains(c))
            .ok_or_else(|| parse_err(line, "a column count from 1 to 64 in Properties", count))?;
        if !matches!(kind, "I" | "R" | "S" | "L") {
            return Err(parse_err(line, "a Properties type I, R, S or L", kind));
        }
        let slot = match (name.to_ascii_lowercase().as_str(), kind) {
            ("id", "I") => Some(&mut id),
            ("type" | "species" | "type_name", "S") => {
                names.push(total);
                None
            }
            ("type_id", "I") => Some(&mut type_id),
            ("pos", "R") if count >= 2 => Some(&mut pos),
            ("radius", "R") => Some(&mut radius),
            ("diameter", "R") => Some(&mut diameter),
            ("velo" | "vel" | "velocities", "R") if count >= 2 => Some(&mut velo),
            _ => None,
        };
        if let Some(slot) = slot
            && slot.is_none()
        {
            *slot = Some(total);
        }
        total += count;
    }
    let pos =
        pos.ok_or_else(|| parse_err(line, "a pos:R:2 or pos:R:3 column in Properties", spec))?;
    let size = match (radius, diameter) {
        (Some(c), _) => Size::Radius(c),
        (None, Some(c)) => Size::Diameter(c),
        (None, None) => {
            return Err(parse_err(
                line,
                "a radius:R:1 or diameter:R:1 column in Properties",
                spec,
            ));
        }
    };
    Ok(Columns {
        total,
        id,
        names,
        type_id,
        pos,
        size,
        velo,
    })
}

/// Split the comment line into `key=value` pairs, values optionally quoted.
fn parse_comment(s: &str, line: usize) -> Result<Vec<(String, String)>, XyzError> {
    let mut out = Vec::new();
    let mut chars = s.trim().chars().peekable();
    loop {
        while chars.peek().is_some_and(|c| c.is_whitespace()) {
            chars.next();
        }
        if chars.peek().is_none() {
            break;
        }
        let mut key = String::new();
        while let Some(&c) = chars.peek() {
            if c == '=' || c.is_whitespace() {
                break;
            }
            key.push(c);
            chars.next();
        }
        if chars.peek() != Some(&'=') {
            // A bare word (allowed by the format, e.g. a flag): keep it as `key=T`.
            out.push((key, "T".to_string()));
            continue;
        }
        chars.next();
        let mut value = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            let mut closed = false;
            for c in chars.by_ref() {
                if c == '"' {
                    closed = true;
                    break;
                }
                value.push(c);
            }
            if !closed {
                return Err(parse_err(line, format!("a closing quote for {key}"), s));
            }
        } else {
            while let Some(&c) = chars.peek() {
                if c.is_whitespace() {
                    break;
                }
                value.push(c);
                chars.next();
            }
        }
        out.push((key, value));
    }
    Ok(out)
}

/// The periodic cell of a `Lattice`, reduced to what jam's box holds: the
/// side `L` and the tilt `a2.x` (any value; only its value modulo `L` matters).
#[derive(Clone, Copy, Debug)]
struct Cell {
    length: f64,
    tilt: f64,
}

/// Parse `Lattice="a1x a1y a1z a2x a2y a2z a3x a3y a3z"` (row-major `a1`,
/// `a2`, `a3`, as ASE and OVITO read it) and refuse, with the reason, any
/// cell that is not a sheared square in the xy plane.
fn parse_lattice(value: &str, line: usize) -> Result<Cell, XyzError> {
    let lat: Vec<f64> = value
        .split_whitespace()
        .map(|v| parse_f64(v, line, "a Lattice entry"))
        .collect::<Result<_, _>>()?;
    let [a1x, a1y, a1z, a2x, a2y, a2z, a3x, a3y, _a3z] = lat[..] else {
        return Err(parse_err(line, "nine numbers in Lattice", value));
    };
    let found = format!("Lattice=\"{value}\"");
    if a1z != 0.0 || a2z != 0.0 || a3x != 0.0 || a3y != 0.0 {
        return Err(parse_err(
            line,
            "a 2D cell, a1 and a2 in the xy plane and a3 along z (jam's disks live in a plane)",
            &found,
        ));
    }
    if !(a1x > 0.0 && a1y == 0.0) {
        return Err(parse_err(
            line,
            "a1 along +x (jam's box is sheared along x, its a1 is (L, 0, 0))",
            &found,
        ));
    }
    let length = a1x;
    if (a2y - length).abs() > 1e-12 * length {
        return Err(parse_err(
            line,
            format!("a square cell, a2.y equal to |a1| = {length} (jam's box is square)"),
            &found,
        ));
    }
    Ok(Cell { length, tilt: a2x })
}

/// Distance between `x` and `y` on the circle of circumference `l`.
fn circular_distance(x: f64, y: f64, l: f64) -> f64 {
    let d = (wrap_coordinate(x, l) - wrap_coordinate(y, l)).abs();
    d.min(l - d)
}

/// The strain and offset of a frame: the `strain` key when given (it is
/// authoritative), else `lees_edwards_offset / L`, else the tilt over `L`.
/// An offset key and a non-zero tilt must agree with the strain modulo `L`.
/// A tilt of exactly 0 is not checked: jam wrote an orthogonal Lattice
/// before it wrote the tilt, with the offset only in the keys.
fn resolve_strain(
    cell: Cell,
    strain_key: Option<f64>,
    offset_key: Option<f64>,
    line: usize,
) -> Result<(f64, f64), XyzError> {
    let l = cell.length;
    let strain = match (strain_key, offset_key) {
        (Some(s), _) => s,
        (None, Some(d)) => d / l,
        (None, None) => wrap_coordinate(cell.tilt, l) / l,
    };
    let offset = offset_for_strain(l, strain);
    if let Some(d) = offset_key
        && circular_distance(d, offset, l) > 1e-9 * l
    {
        return Err(parse_err(
            line,
            format!("lees_edwards_offset consistent with strain (L * frac(strain) = {offset})"),
            &d.to_string(),
        ));
    }
    if cell.tilt != 0.0 && circular_distance(cell.tilt, offset, l) > 1e-9 * l {
        return Err(parse_err(
            line,
            format!(
                "a Lattice tilt a2.x equal modulo L to the offset of the strain (L * frac(strain) = {offset})"
            ),
            &format!("a2.x = {}", cell.tilt),
        ));
    }
    Ok((strain, offset))
}

/// The comment line, parsed: box, run state and column layout.
#[derive(Debug)]
struct Header {
    /// Its 1-based line number.
    line: usize,
    cols: Columns,
    length: f64,
    strain: f64,
    offset: f64,
    shear_rate: f64,
    time: f64,
    step: u64,
    phi: Option<f64>,
}

fn parse_header(comment: &str, line: usize) -> Result<Header, XyzError> {
    let pairs = parse_comment(comment, line)?;
    let get = |k: &str| {
        pairs
            .iter()
            .find(|(key, _)| key.eq_ignore_ascii_case(k))
            .map(|(_, v)| v.as_str())
    };
    let number = |k: &str| -> Result<Option<f64>, XyzError> {
        get(k).map(|v| parse_f64(v, line, k)).transpose()
    };
    let lattice = get("Lattice").ok_or_else(|| parse_err(line, "Lattice=\"...\"", comment))?;
    let cell = parse_lattice(lattice, line)?;
    let props = get("Properties").ok_or_else(|| parse_err(line, "Properties=...", comment))?;
    let cols = parse_properties(props, line)?;
    let (strain, offset) = resolve_strain(
        cell,
        number("strain")?,
        number("lees_edwards_offset")?,
        line,
    )?;
    let step = match get("step") {
        Some(v) => v
            .parse::<u64>()
            .map_err(|_| parse_err(line, "a non-negative integer step", v))?,
        None => 0,
    };
    Ok(Header {
        line,
        cols,
        length: cell.length,
        strain,
        offset,
        shear_rate: number("shear_rate")?.unwrap_or(0.0),
        time: number("time")?.unwrap_or(0.0),
        step,
        phi: number("phi")?,
    })
}

/// One particle line, parsed.
struct ParticleLine {
    pos: DVec2,
    diameter: f64,
    id: Option<u32>,
    species: Option<Species>,
    velocity: Option<DVec2>,
}

/// The particle lines of a frame, before species are settled.
struct Body {
    /// Positions, diameters and ids (species still empty).
    particles: Particles,
    /// The species each line named, if any.
    species: Vec<Option<Species>>,
    /// Velocities, when the frame has a velocity column.
    velocity: Option<Vec<DVec2>>,
}

/// A species name: jam's `small`/`big` (any case) or its old `S`/`B`.
fn species_from_name(s: &str) -> Option<Species> {
    if s == "S" || s.eq_ignore_ascii_case("small") {
        Some(Species::Small)
    } else if s == "B" || s.eq_ignore_ascii_case("big") {
        Some(Species::Big)
    } else {
        None
    }
}

fn parse_particle_line(
    line: &str,
    line_no: usize,
    cols: &Columns,
) -> Result<ParticleLine, XyzError> {
    let tokens: Vec<&str> = line.split_whitespace().collect();
    if tokens.len() < cols.total {
        return Err(parse_err(
            line_no,
            format!("{} columns as Properties says", cols.total),
            line,
        ));
    }
    let num = |c: usize, what: &str| parse_f64(tokens[c], line_no, what);
    let pos = DVec2::new(num(cols.pos, "x")?, num(cols.pos + 1, "y")?);
    let (diameter, size_col) = match cols.size {
        Size::Radius(c) => (2.0 * num(c, "radius")?, c),
        Size::Diameter(c) => (num(c, "diameter")?, c),
    };
    if diameter <= 0.0 {
        return Err(parse_err(
            line_no,
            "a positive radius or diameter",
            tokens[size_col],
        ));
    }
    let id = cols
        .id
        .map(|c| {
            tokens[c]
                .parse::<u32>()
                .map_err(|_| parse_err(line_no, "a non-negative integer id", tokens[c]))
        })
        .transpose()?;
    let type_id = cols
        .type_id
        .map(|c| {
            tokens[c]
                .parse::<i64>()
                .map_err(|_| parse_err(line_no, "an integer type_id", tokens[c]))
        })
        .transpose()?;
    let species = cols
        .names
        .iter()
        .find_map(|&c| species_from_name(tokens[c]))
        .or(match type_id {
            Some(0) => Some(Species::Small),
            Some(1) => Some(Species::Big),
            _ => None,
        });
    let velocity = cols
        .velo
        .map(|c| Ok::<_, XyzError>(DVec2::new(num(c, "vx")?, num(c + 1, "vy")?)))
        .transpose()?;
    Ok(ParticleLine {
        pos,
        diameter,
        id,
        species,
        velocity,
    })
}

/// Particles whose species column named no jam species get one from their
/// diameter: the smallest diameter is small, the others big.
fn settle_species(given: &[Option<Species>], diameter: &[f64]) -> Vec<Species> {
    let d_min = diameter.iter().copied().fold(f64::INFINITY, f64::min);
    given
        .iter()
        .zip(diameter)
        .map(|(s, &d)| {
            s.unwrap_or(if d <= d_min {
                Species::Small
            } else {
                Species::Big
            })
        })
        .collect()
}

/// Ids must be a permutation of `0..N`; `first_line` is that of particle 0.
fn check_ids(ids: &[u32], first_line: usize) -> Result<(), XyzError> {
    let n = ids.len();
    let mut seen = vec![false; n];
    for (k, &id) in ids.iter().enumerate() {
        let slot = seen.get_mut(id as usize).filter(|s| !**s).ok_or_else(|| {
            parse_err(
                first_line + k,
                format!("a unique id below {n}"),
                &id.to_string(),
            )
        })?;
        *slot = true;
    }
    Ok(())
}

/// The minimum image is the only contact image when `L >= 2 d_max`
/// (docs/model.md, "Particles and box"): refuse a larger diameter, at its line.
fn check_diameters_fit(diameter: &[f64], length: f64, first_line: usize) -> Result<(), XyzError> {
    let half = 0.5 * length;
    match diameter.iter().position(|&d| d > half) {
        Some(k) => Err(parse_err(
            first_line + k,
            format!(
                "a diameter at most L/2 = {half} (beyond it a pair can touch through two images and jam's minimum image fails)"
            ),
            &format!("diameter {}", diameter[k]),
        )),
        None => Ok(()),
    }
}

impl<R: BufRead> XyzReader<R> {
    /// A reader over `inner`.
    pub fn new(inner: R) -> Self {
        Self {
            inner,
            line_no: 0,
            buf: String::new(),
        }
    }

    fn next_line(&mut self) -> Result<Option<&str>, XyzError> {
        self.buf.clear();
        let read = self.inner.read_line(&mut self.buf)?;
        if read == 0 {
            return Ok(None);
        }
        self.line_no += 1;
        Ok(Some(self.buf.trim_end_matches(['\n', '\r'])))
    }

    /// The count line, or `None` at the end of the input (blank lines
    /// between frames are skipped).
    fn read_count(&mut self) -> Result<Option<usize>, XyzError> {
        loop {
            let line_no = self.line_no + 1;
            match self.next_line()? {
                None => return Ok(None),
                Some(l) if l.trim().is_empty() => continue,
                Some(l) => {
                    let t = l.trim();
                    return t.parse::<usize>().map(Some).map_err(|_| {
                        parse_err(line_no, "the number of particles (an integer)", t)
                    });
                }
            }
        }
    }

    fn read_header(&mut self) -> Result<Header, XyzError> {
        let line = self.line_no + 1;
        let comment = self
            .next_line()?
            .ok_or_else(|| parse_err(line, "the comment line with Lattice and Properties", ""))?
            .to_string();
        parse_header(&comment, line)
    }

    /// The `n` particle lines. The count is never trusted for allocation:
    /// vectors grow as lines arrive.
    fn read_particles(&mut self, n: usize, cols: &Columns) -> Result<Body, XyzError> {
        let cap = n.min(1 << 16);
        let mut p = Particles {
            pos: Vec::with_capacity(cap),
            diameter: Vec::with_capacity(cap),
            species: Vec::new(),
            id: Vec::with_capacity(cap),
        };
        let mut species = Vec::with_capacity(cap);
        let mut velocity = cols.velo.map(|_| Vec::with_capacity(cap));
        let mut line_buf = String::new();
        for k in 0..n {
            let line_no = self.line_no + 1;
            if self.next_line()?.is_none() {
                return Err(parse_err(
                    line_no,
                    format!("particle line {} of {n}", k + 1),
                    "end of file",
                ));
            }
            std::mem::swap(&mut line_buf, &mut self.buf);
            let line = parse_particle_line(line_buf.trim_end_matches(['\n', '\r']), line_no, cols)?;
            p.pos.push(line.pos);
            p.diameter.push(line.diameter);
            p.id.push(line.id.unwrap_or(k as u32));
            species.push(line.species);
            if let (Some(v), Some(q)) = (velocity.as_mut(), line.velocity) {
                v.push(q);
            }
        }
        Ok(Body {
            particles: p,
            species,
            velocity,
        })
    }

    /// The next frame, or `None` at the end of the input.
    ///
    /// # Errors
    /// [`XyzError::Parse`] naming the line and what was expected, or why
    /// jam's model cannot hold what is there.
    pub fn next_frame(&mut self) -> Result<Option<XyzFrame>, XyzError> {
        let Some(n) = self.read_count()? else {
            return Ok(None);
        };
        let h = self.read_header()?;
        let Body {
            mut particles,
            species,
            velocity,
        } = self.read_particles(n, &h.cols)?;
        particles.species = settle_species(&species, &particles.diameter);
        check_ids(&particles.id, h.line + 1)?;
        check_diameters_fit(&particles.diameter, h.length, h.line + 1)?;
        let phi = h
            .phi
            .unwrap_or_else(|| particles.packing_fraction(h.length));
        Ok(Some(XyzFrame {
            length: h.length,
            strain: h.strain,
            lees_edwards_offset: h.offset,
            shear_rate: h.shear_rate,
            time: h.time,
            step: h.step,
            phi,
            particles,
            velocity,
        }))
    }
}
