//! HOOMD-blue's GSD trajectories read as jam's frames
//! (docs/interop/lammps_analyze.md, "HOOMD-blue's GSD files").
//!
//! No Rust crate reads GSD (searched crates.io on 2026-12-17), so this reads
//! the file layer as its specification lays it out (GSD file layer 1.0 and
//! 2.x, all little-endian):
//!
//! - a 256-byte **header**: `magic = 0x65DF65DF65DF65DF`, the index's
//!   location and allocated entries, the name list's location and size (in
//!   64-byte units), the schema version, the file layer version
//!   (`major << 16 | minor`), and the application and schema names;
//! - the **name list**: chunk names, each ended by a 0 byte (layer 1.0:
//!   one per 64-byte slot), ended by an empty name;
//! - the **index**: 32-byte entries `frame: u64, N: u64, location: i64,
//!   M: u32, id: u16 (the name's position in the list), type: u8, flags: u8`,
//!   ended by an entry at location 0;
//! - each **chunk**: `N x M` values of the entry's type (1–8: unsigned and
//!   signed integers of 8 to 64 bits, 9: float32, 10: float64, 11: char).
//!
//! and then HOOMD's schema (`hoomd`): a chunk missing from a frame takes its
//! value in frame 0, else the schema's default. What jam reads:
//!
//! - `configuration/box` `[Lx, Ly, Lz, xy, xz, yz]`: the cell spanned by
//!   `(Lx, 0)` and `(xy Ly, Ly)`, so the Lees–Edwards offset is `xy Ly`
//!   (wrapped into `[0, L)`); `Lx = Ly` is required (to float32 round-off,
//!   `1e-6`), `xz = yz = 0`, and `configuration/dimensions` must be 2;
//! - `particles/position` (`N x 3`, in `[-L/2, L/2)`: shifted by `L/2` into
//!   jam's box), `particles/diameter`, `particles/velocity` when the file
//!   has it (else the frame has no velocities), `configuration/step` as the
//!   step. Species follow the diameter, as for LAMMPS dumps.
//!
//! HOOMD stores positions, velocities and the box in float32: a frame read
//! here holds them to about `6e-8` relative, `2e-5` absolute at `L = 300`,
//! so its statics are those of that rounded configuration.
//!
//! Errors name the byte offset and the chunk. Nothing is allocated from a
//! count before the count is checked against the file's length.

use std::collections::BTreeMap;
use std::io::{Read, Seek, SeekFrom};

use glam::DVec2;
use thiserror::Error;

use crate::lammps::{DumpOptions, ForeignParticle, FrameHeader, foreign_frame, strain_of_tilt};
use crate::xyz::XyzFrame;

/// The first 8 bytes of every GSD file.
pub const GSD_MAGIC: u64 = 0x65DF_65DF_65DF_65DF;

/// A GSD file that could not be read, or that jam's model cannot hold.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum GsdError {
    /// Malformed content, or content jam's model cannot hold.
    #[error("byte {offset}: expected {expected}, found {found}")]
    Format {
        /// Byte offset in the file where the problem is.
        offset: u64,
        /// What the reader expected (and, for a refusal, why).
        expected: String,
        /// What it found.
        found: String,
    },
    /// The underlying reader failed.
    #[error("i/o error: {0}")]
    Io(#[from] std::io::Error),
}

fn format_err(offset: u64, expected: impl Into<String>, found: impl Into<String>) -> GsdError {
    GsdError::Format {
        offset,
        expected: expected.into(),
        found: found.into(),
    }
}

/// `true` when `head` (the first bytes of a file) starts with GSD's magic.
pub fn is_gsd(head: &[u8]) -> bool {
    head.len() >= 8 && head[..8] == GSD_MAGIC.to_le_bytes()
}

/// One index entry: a chunk of `n x m` values of `type_id` at `location`.
#[derive(Clone, Copy, Debug)]
struct Entry {
    n: u64,
    m: u32,
    type_id: u8,
    location: u64,
    /// Where the entry itself is, for messages.
    at: u64,
}

/// Bytes of one value of a GSD type, `None` for an unknown type.
fn type_size(type_id: u8) -> Option<u64> {
    match type_id {
        1 | 5 | 11 => Some(1),
        2 | 6 => Some(2),
        3 | 7 | 9 => Some(4),
        4 | 8 | 10 => Some(8),
        _ => None,
    }
}

/// An open GSD file: its names and its index, by frame.
struct GsdFile<R> {
    inner: R,
    len: u64,
    names: Vec<String>,
    /// frame -> name id -> entry.
    frames: BTreeMap<u64, BTreeMap<u16, Entry>>,
}

/// The `K` bytes of `b` from `k` (callers index inside buffers whose
/// length they checked).
fn bytes<const K: usize>(b: &[u8], k: usize) -> [u8; K] {
    let mut a = [0; K];
    a.copy_from_slice(&b[k..k + K]);
    a
}

fn u64_at(b: &[u8], k: usize) -> u64 {
    u64::from_le_bytes(bytes(b, k))
}

impl<R: Read + Seek> GsdFile<R> {
    fn read_at(&mut self, offset: u64, len: u64, what: &str) -> Result<Vec<u8>, GsdError> {
        if offset.checked_add(len).is_none_or(|end| end > self.len) {
            return Err(format_err(
                offset,
                format!("{what}: {len} bytes inside the file"),
                format!("a file of {} bytes", self.len),
            ));
        }
        self.inner.seek(SeekFrom::Start(offset))?;
        let mut buf =
            vec![
                0;
                usize::try_from(len).map_err(|_| format_err(offset, "a size", len.to_string()))?
            ];
        self.inner.read_exact(&mut buf)?;
        Ok(buf)
    }

    fn open(mut inner: R) -> Result<Self, GsdError> {
        let len = inner.seek(SeekFrom::End(0))?;
        let mut file = Self {
            inner,
            len,
            names: Vec::new(),
            frames: BTreeMap::new(),
        };
        let h = file.read_at(0, 256, "the 256-byte GSD header")?;
        if u64_at(&h, 0) != GSD_MAGIC {
            return Err(format_err(0, "GSD's magic number", "other bytes"));
        }
        let version = u32::from_le_bytes(bytes(&h, 44));
        let major = version >> 16;
        if !(1..=2).contains(&major) {
            return Err(format_err(
                44,
                "GSD file layer version 1.x or 2.x",
                format!("{}.{}", major, version & 0xffff),
            ));
        }
        let schema = String::from_utf8_lossy(&h[112..176])
            .trim_end_matches('\0')
            .to_string();
        if schema != "hoomd" {
            return Err(format_err(
                112,
                "the schema \"hoomd\" (HOOMD-blue's)",
                format!("{schema:?}"),
            ));
        }
        let (index_at, index_entries) = (u64_at(&h, 8), u64_at(&h, 16));
        let (names_at, names_units) = (u64_at(&h, 24), u64_at(&h, 32));
        let names_len = names_units.saturating_mul(64);
        let raw = file.read_at(names_at, names_len, "the name list")?;
        file.names = if major == 1 {
            raw.chunks(64)
                .map(|slot| slot.split(|&b| b == 0).next().unwrap_or(&[]))
                .take_while(|name| !name.is_empty())
                .map(|name| String::from_utf8_lossy(name).into_owned())
                .collect()
        } else {
            raw.split(|&b| b == 0)
                .take_while(|name| !name.is_empty())
                .map(|name| String::from_utf8_lossy(name).into_owned())
                .collect()
        };
        let index_len = index_entries.saturating_mul(32);
        let index = file.read_at(index_at, index_len, "the index")?;
        for (k, e) in index.chunks_exact(32).enumerate() {
            let at = index_at + 32 * k as u64;
            let frame = u64_at(e, 0);
            if frame >= index_entries {
                return Err(format_err(
                    at,
                    format!("a frame number below the index's {index_entries} entries"),
                    frame.to_string(),
                ));
            }
            let n = u64_at(e, 8);
            let location = u64_at(e, 16);
            if location == 0 {
                break;
            }
            let m = u32::from_le_bytes(bytes(e, 24));
            let id = u16::from_le_bytes(bytes(e, 28));
            let type_id = e[30];
            let Some(size) = type_size(type_id) else {
                return Err(format_err(
                    at + 30,
                    "a GSD type 1..=11",
                    type_id.to_string(),
                ));
            };
            if usize::from(id) >= file.names.len() {
                return Err(format_err(
                    at + 28,
                    format!("a name id below the {} names", file.names.len()),
                    id.to_string(),
                ));
            }
            let bytes = n
                .checked_mul(u64::from(m))
                .and_then(|c| c.checked_mul(size));
            if bytes.is_none_or(|b| location.checked_add(b).is_none_or(|end| end > len)) {
                return Err(format_err(
                    at,
                    format!("chunk {} inside the file", file.names[usize::from(id)]),
                    format!("{n} x {m} values at byte {location} of {len}"),
                ));
            }
            let entry = Entry {
                n,
                m,
                type_id,
                location,
                at,
            };
            file.frames.entry(frame).or_default().insert(id, entry);
        }
        Ok(file)
    }

    /// The entry of `name` in `frame`, else in frame 0 (HOOMD's rule).
    fn entry(&self, frame: u64, name: &str) -> Option<Entry> {
        let id = u16::try_from(self.names.iter().position(|n| n == name)?).ok()?;
        [frame, 0]
            .iter()
            .find_map(|f| self.frames.get(f).and_then(|m| m.get(&id)).copied())
    }

    /// The chunk as `n x m` f64 values (integers converted exactly up to
    /// 2^53), or `None` when neither this frame nor frame 0 holds it.
    fn values(
        &mut self,
        frame: u64,
        name: &str,
        m: u32,
    ) -> Result<Option<(u64, Vec<f64>)>, GsdError> {
        let Some(e) = self.entry(frame, name) else {
            return Ok(None);
        };
        if e.m != m {
            return Err(format_err(
                e.at,
                format!("{name} with {m} column(s)"),
                format!("{} x {}", e.n, e.m),
            ));
        }
        let size = type_size(e.type_id).unwrap_or(8); // checked at open
        let raw = self.read_at(e.location, e.n * u64::from(e.m) * size, name)?;
        let size = size as usize;
        let v: Vec<f64> = raw
            .chunks_exact(size)
            .map(|b| match e.type_id {
                1 | 11 => f64::from(b[0]),
                2 => f64::from(u16::from_le_bytes([b[0], b[1]])),
                3 => f64::from(u32::from_le_bytes(bytes(b, 0))),
                4 => u64::from_le_bytes(bytes(b, 0)) as f64,
                5 => f64::from(b[0] as i8),
                6 => f64::from(i16::from_le_bytes([b[0], b[1]])),
                7 => f64::from(i32::from_le_bytes(bytes(b, 0))),
                8 => i64::from_le_bytes(bytes(b, 0)) as f64,
                9 => f64::from(f32::from_le_bytes(bytes(b, 0))),
                _ => f64::from_le_bytes(bytes(b, 0)),
            })
            .collect();
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(format_err(
                e.location + (k * size) as u64,
                format!("finite values in {name}"),
                v[k].to_string(),
            ));
        }
        Ok(Some((e.n, v)))
    }

    /// A chunk that must be there (in this frame or frame 0).
    fn required(&mut self, frame: u64, name: &str, m: u32) -> Result<(u64, Vec<f64>), GsdError> {
        self.values(frame, name, m)?.ok_or_else(|| {
            format_err(
                256,
                format!("a chunk {name} in frame {frame} or frame 0"),
                "none",
            )
        })
    }

    fn frame(&mut self, frame: u64, options: &DumpOptions) -> Result<XyzFrame, GsdError> {
        let box_at = self
            .entry(frame, "configuration/box")
            .map_or(256, |e| e.location);
        if let Some((_, d)) = self.values(frame, "configuration/dimensions", 1)?
            && d.first() != Some(&2.0)
        {
            return Err(format_err(
                box_at,
                "configuration/dimensions = 2 (jam's disks live in a plane)",
                format!("{:?}", d.first()),
            ));
        }
        let (_, b) = self.required(frame, "configuration/box", 1)?;
        if b.len() != 6 {
            return Err(format_err(
                box_at,
                "configuration/box with 6 values [Lx, Ly, Lz, xy, xz, yz]",
                b.len().to_string(),
            ));
        }
        let (lx, ly, xy, xz, yz) = (b[0], b[1], b[3], b[4], b[5]);
        if ly.is_nan() || ly <= 0.0 || (lx - ly).abs() > 1e-6 * ly {
            return Err(format_err(
                box_at,
                "a square box, Lx = Ly > 0 (jam's box is square)",
                format!("Lx = {lx}, Ly = {ly}"),
            ));
        }
        if xz != 0.0 || yz != 0.0 {
            return Err(format_err(
                box_at,
                "no xz or yz tilt (jam shears x along y only)",
                format!("xz = {xz}, yz = {yz}"),
            ));
        }
        let l = ly;
        let step = match self.values(frame, "configuration/step", 1)? {
            Some((_, s)) => s.first().copied().unwrap_or(0.0) as u64,
            None => 0,
        };
        let (strain, offset) = strain_of_tilt(l, xy * ly, step, options, 1e-6)
            .map_err(|(expected, found)| format_err(box_at, expected, found))?;
        let (n, pos) = self.required(frame, "particles/position", 3)?;
        let pos_at = self
            .entry(frame, "particles/position")
            .map_or(256, |e| e.location);
        if n == 0 {
            return Err(format_err(pos_at, "at least one particle", "0"));
        }
        let same_n = |what: &str, count: u64, at: u64| {
            if count == n {
                Ok(())
            } else {
                Err(format_err(
                    at,
                    format!("{what} for each of the {n} particles"),
                    count.to_string(),
                ))
            }
        };
        let diameter = match self.values(frame, "particles/diameter", 1)? {
            Some((count, d)) => {
                same_n("particles/diameter", count, pos_at)?;
                d
            }
            None => vec![1.0; pos.len() / 3],
        };
        let velocity = match self.values(frame, "particles/velocity", 3)? {
            Some((count, v)) => {
                same_n("particles/velocity", count, pos_at)?;
                Some(v)
            }
            None => None,
        };
        if let Some(k) = pos.chunks_exact(3).position(|p| p[2].abs() > 1e-9 * l) {
            return Err(format_err(
                pos_at + 12 * k as u64,
                "every particle at z = 0 (jam's disks live in a plane)",
                format!("z = {}", pos[3 * k + 2]),
            ));
        }
        if let Some(k) = diameter.iter().position(|&d| d.is_nan() || d <= 0.0) {
            return Err(format_err(
                pos_at,
                "positive diameters",
                format!("diameter {} of particle {k}", diameter[k]),
            ));
        }
        let centre = DVec2::splat(0.5 * l);
        let particles: Vec<ForeignParticle> = (0..diameter.len())
            .map(|k| ForeignParticle {
                pos: DVec2::new(pos[3 * k], pos[3 * k + 1]) + centre,
                diameter: diameter[k],
                velocity: velocity
                    .as_ref()
                    .map(|v| DVec2::new(v[3 * k], v[3 * k + 1])),
            })
            .collect();
        let head = FrameHeader {
            length: l,
            strain,
            offset,
            shear_rate: options.shear_rate,
            time: 0.0,
            step,
        };
        foreign_frame(&head, &particles)
            .map_err(|(k, expected, found)| format_err(pos_at + 12 * k as u64, expected, found))
    }
}

/// Every frame of a GSD file written with HOOMD's schema.
///
/// # Errors
/// [`GsdError::Format`] naming the byte offset and what was expected (or
/// why jam's model cannot hold it); [`GsdError::Io`] when reading fails.
pub fn read_gsd<R: Read + Seek>(r: R, options: &DumpOptions) -> Result<Vec<XyzFrame>, GsdError> {
    let mut file = GsdFile::open(r)?;
    // The frames are 0 ..= the last one in the index (each below the
    // index's size, so at most one per 32 bytes of file). A frame may take
    // any chunk from frame 0, its positions too, so a small file can name
    // many copies of one configuration: what is built is bounded by
    // `EXPANSION` times the particles the file could hold itself.
    const EXPANSION: u64 = 64;
    let count = file.frames.keys().next_back().map_or(0, |last| last + 1);
    let budget = EXPANSION * (file.len / 12) + (1 << 20);
    let mut built = 0u64;
    let mut frames = Vec::new();
    for f in 0..count {
        let frame = file.frame(f, options)?;
        built += frame.particles.len() as u64;
        if built > budget {
            return Err(format_err(
                256,
                format!(
                    "at most {budget} particles over all frames ({EXPANSION} times what a file of {} bytes holds: frames that repeat frame 0's positions)",
                    file.len
                ),
                format!("{built} by frame {f}"),
            ));
        }
        frames.push(frame);
    }
    Ok(frames)
}
