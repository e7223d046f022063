//! Extended-XYZ frames exactly as docs/model.md ("Extended XYZ").
//!
//! Writing uses Rust's shortest round-trip float formatting, so reading a
//! frame back gives the same bits. Reading parses `Properties` generally:
//! columns in any order, extra columns (from ASE, OVITO, LAMMPS) ignored,
//! `velo` optional, `radius` or `diameter` accepted, `species` and `id`
//! optional (species then follow from the diameters, ids from the order).

use std::io::{BufRead, Write};

use glam::DVec2;
use thiserror::Error;

use crate::geometry::{offset_for_strain, wrap_coordinate};
use crate::particles::{Particles, Species};

/// A reading or writing error; reading errors name the 1-based line number
/// and what was expected there.
#[derive(Debug, Error)]
pub enum XyzError {
    /// Malformed content.
    #[error("line {line}: expected {expected}, found {found}")]
    Parse {
        /// 1-based line number in the file.
        line: usize,
        /// What the reader expected.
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

/// Write one frame. Positions are wrapped into `[0, L)^2` as written.
///
/// # Errors
/// [`XyzError::NonFinite`] for a NaN or infinite value (nothing is written);
/// [`XyzError::Io`] when writing fails.
pub fn write_frame<W: Write>(w: &mut W, frame: &XyzFrame) -> Result<(), XyzError> {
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
    let n = p.len();
    let l = frame.length;
    let bx = crate::LeesEdwardsBox::new(l, frame.strain);
    writeln!(w, "{n}")?;
    let props = if frame.velocity.is_some() {
        "id:I:1:species:S:1:pos:R:3:radius:R:1:velo:R:3"
    } else {
        "id:I:1:species:S:1:pos:R:3:radius:R:1"
    };
    writeln!(
        w,
        "Lattice=\"{l:?} 0 0 0 {l:?} 0 0 0 1\" Properties={props} pbc=\"T T F\" strain={:?} lees_edwards_offset={:?} shear_rate={:?} time={:?} step={} phi={:?}",
        frame.strain,
        frame.lees_edwards_offset,
        frame.shear_rate,
        frame.time,
        frame.step,
        frame.phi
    )?;
    for i in 0..n {
        let q = bx.wrap(p.pos[i]);
        write!(
            w,
            "{} {} {:?} {:?} 0 {:?}",
            p.id[i],
            p.species[i].symbol(),
            q.x,
            q.y,
            0.5 * p.diameter[i]
        )?;
        if let Some(v) = &frame.velocity {
            write!(w, " {:?} {:?} 0", v[i].x, v[i].y)?;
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
    let mut found: String = found.chars().take(60).collect();
    if found.is_empty() {
        found = "nothing".into();
    }
    XyzError::Parse {
        line,
        expected: expected.into(),
        found,
    }
}

/// Where each quantity sits among the columns of a particle line.
#[derive(Debug, Default)]
struct Columns {
    total: usize,
    id: Option<usize>,
    species: Option<usize>,
    pos: Option<usize>,
    radius: Option<usize>,
    diameter: Option<usize>,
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
    let mut cols = Columns::default();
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
        let at = cols.total;
        let slot = match name.to_ascii_lowercase().as_str() {
            "id" if kind == "I" => Some(&mut cols.id),
            "species" | "type_name" if kind == "S" => Some(&mut cols.species),
            "pos" if kind == "R" && count >= 2 => Some(&mut cols.pos),
            "radius" if kind == "R" => Some(&mut cols.radius),
            "diameter" if kind == "R" => Some(&mut cols.diameter),
            "velo" | "vel" | "velocities" if kind == "R" && count >= 2 => Some(&mut cols.velo),
            _ => None,
        };
        if let Some(slot) = slot
            && slot.is_none()
        {
            *slot = Some(at);
        }
        cols.total += count;
    }
    if cols.pos.is_none() {
        return Err(parse_err(
            line,
            "a pos:R:2 or pos:R:3 column in Properties",
            spec,
        ));
    }
    if cols.radius.is_none() && cols.diameter.is_none() {
        return Err(parse_err(
            line,
            "a radius:R:1 or diameter:R:1 column in Properties",
            spec,
        ));
    }
    Ok(cols)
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

fn parse_f64(s: &str, line: usize, what: &str) -> Result<f64, XyzError> {
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| parse_err(line, format!("a finite number for {what}"), s))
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

    /// The next frame, or `None` at the end of the input.
    ///
    /// # Errors
    /// [`XyzError::Parse`] naming the line and what was expected.
    pub fn next_frame(&mut self) -> Result<Option<XyzFrame>, XyzError> {
        // Count line (blank lines between frames are skipped).
        let n = loop {
            let line_no = self.line_no + 1;
            match self.next_line()? {
                None => return Ok(None),
                Some(l) if l.trim().is_empty() => continue,
                Some(l) => {
                    let t = l.trim();
                    break t.parse::<usize>().map_err(|_| {
                        parse_err(line_no, "the number of particles (an integer)", t)
                    })?;
                }
            }
        };
        let header_line = self.line_no + 1;
        let comment = self
            .next_line()?
            .ok_or_else(|| {
                parse_err(
                    header_line,
                    "the comment line with Lattice and Properties",
                    "",
                )
            })?
            .to_string();
        let pairs = parse_comment(&comment, header_line)?;
        let get = |k: &str| {
            pairs
                .iter()
                .find(|(key, _)| key.eq_ignore_ascii_case(k))
                .map(|(_, v)| v.as_str())
        };
        let lattice =
            get("Lattice").ok_or_else(|| parse_err(header_line, "Lattice=\"...\"", &comment))?;
        let lat: Vec<f64> = lattice
            .split_whitespace()
            .map(|v| parse_f64(v, header_line, "a Lattice entry"))
            .collect::<Result<_, _>>()?;
        if lat.len() != 9 {
            return Err(parse_err(header_line, "nine numbers in Lattice", lattice));
        }
        let length = lat[0];
        let square = length > 0.0
            && lat[1] == 0.0
            && lat[3] == 0.0
            && lat[2] == 0.0
            && lat[5] == 0.0
            && lat[6] == 0.0
            && lat[7] == 0.0
            && (lat[4] - length).abs() <= 1e-12 * length;
        if !square {
            return Err(parse_err(
                header_line,
                "a square orthogonal Lattice \"L 0 0 0 L 0 0 0 Lz\"",
                lattice,
            ));
        }
        let props =
            get("Properties").ok_or_else(|| parse_err(header_line, "Properties=...", &comment))?;
        let cols = parse_properties(props, header_line)?;
        let number = |k: &str| -> Result<Option<f64>, XyzError> {
            get(k).map(|v| parse_f64(v, header_line, k)).transpose()
        };
        let strain_given = number("strain")?;
        let offset_given = number("lees_edwards_offset")?;
        let strain = match (strain_given, offset_given) {
            (Some(s), _) => s,
            (None, Some(d)) => d / length,
            (None, None) => 0.0,
        };
        let offset = offset_for_strain(length, strain);
        if let Some(d) = offset_given {
            let d_wrapped = wrap_coordinate(d, length);
            let mismatch = (d_wrapped - offset)
                .abs()
                .min(length - (d_wrapped - offset).abs());
            if mismatch > 1e-9 * length {
                return Err(parse_err(
                    header_line,
                    format!(
                        "lees_edwards_offset consistent with strain (L * frac(strain) = {offset})"
                    ),
                    &d.to_string(),
                ));
            }
        }
        let step = match get("step") {
            Some(v) => v
                .parse::<u64>()
                .map_err(|_| parse_err(header_line, "a non-negative integer step", v))?,
            None => 0,
        };

        // Never trust the count for allocation: grow as lines arrive.
        let cap = n.min(1 << 16);
        let mut particles = Particles {
            pos: Vec::with_capacity(cap),
            diameter: Vec::with_capacity(cap),
            species: Vec::with_capacity(cap),
            id: Vec::with_capacity(cap),
        };
        let mut species_given: Vec<Option<Species>> = Vec::with_capacity(cap);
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
            let line = line_buf.trim_end_matches(['\n', '\r']);
            let tokens: Vec<&str> = line.split_whitespace().collect();
            if tokens.len() < cols.total {
                return Err(parse_err(
                    line_no,
                    format!("{} columns as Properties says", cols.total),
                    line,
                ));
            }
            let num = |c: usize, what: &str| parse_f64(tokens[c], line_no, what);
            let pos_c = cols.pos.unwrap_or(0);
            particles
                .pos
                .push(DVec2::new(num(pos_c, "x")?, num(pos_c + 1, "y")?));
            let d = match (cols.radius, cols.diameter) {
                (Some(c), _) => 2.0 * num(c, "radius")?,
                (None, Some(c)) => num(c, "diameter")?,
                (None, None) => unreachable_free_default(),
            };
            if d <= 0.0 {
                return Err(parse_err(
                    line_no,
                    "a positive radius or diameter",
                    tokens[cols.radius.or(cols.diameter).unwrap_or(0)],
                ));
            }
            particles.diameter.push(d);
            let id = match cols.id {
                Some(c) => tokens[c]
                    .parse::<u32>()
                    .map_err(|_| parse_err(line_no, "a non-negative integer id", tokens[c]))?,
                None => k as u32,
            };
            particles.id.push(id);
            species_given.push(match cols.species {
                Some(c) => match tokens[c] {
                    "S" => Some(Species::Small),
                    "B" => Some(Species::Big),
                    _ => None,
                },
                None => None,
            });
            if let (Some(v), Some(c)) = (velocity.as_mut(), cols.velo) {
                v.push(DVec2::new(num(c, "vx")?, num(c + 1, "vy")?));
            }
        }
        // Species not given as S/B: the smallest diameter is small, others big.
        let d_min = particles
            .diameter
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        particles.species = species_given
            .iter()
            .zip(&particles.diameter)
            .map(|(s, &d)| {
                s.unwrap_or(if d <= d_min {
                    Species::Small
                } else {
                    Species::Big
                })
            })
            .collect();
        // Ids must be a permutation of 0..N.
        let mut seen = vec![false; n];
        for (k, &id) in particles.id.iter().enumerate() {
            let slot = seen.get_mut(id as usize).filter(|s| !**s).ok_or_else(|| {
                parse_err(
                    header_line + 1 + k,
                    format!("a unique id below {n}"),
                    &id.to_string(),
                )
            })?;
            *slot = true;
        }
        let phi = match number("phi")? {
            Some(v) => v,
            None => particles.packing_fraction(length),
        };
        Ok(Some(XyzFrame {
            length,
            strain,
            lees_edwards_offset: offset,
            shear_rate: number("shear_rate")?.unwrap_or(0.0),
            time: number("time")?.unwrap_or(0.0),
            step,
            phi,
            particles,
            velocity,
        }))
    }
}

#[inline]
fn unreachable_free_default() -> f64 {
    // parse_properties guarantees radius or diameter; keep a finite fallback
    // rather than a panic in library code.
    1.0
}
