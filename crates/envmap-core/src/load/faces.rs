//! Six faces: a folder of files named by one of the naming schemes, or six files held in
//! memory (the browser), checked to be square, of one size and of one kind.

use super::*;
use rayon::prelude::*;
use resample::{Cell, FaceOut, fill_face};
use std::sync::atomic::{AtomicU64, Ordering};

/// The accepted face names, in layer order, for each naming scheme.
pub(super) const SCHEMES: [[&str; 6]; 3] = [
    crate::cube::FACE_FILE_NAMES,
    ["px", "nx", "py", "ny", "pz", "nz"],
    ["right", "left", "top", "bottom", "front", "back"],
];
pub(super) const EXTENSIONS: [&str; 5] = ["png", "jpg", "jpeg", "hdr", "exr"];

/// Find the six face files of a folder: the naming scheme with the most matches wins.
pub fn find_faces(dir: &Path) -> Result<[PathBuf; 6], EnvError> {
    let io = |source| EnvError::Io { path: dir.to_path_buf(), source };
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        names.push(entry.map_err(io)?.path());
    }
    select_faces(dir, names)
}

/// Pick the six faces among `candidates` by their names (`dir` names the set in errors).
pub(super) fn select_faces(dir: &Path, candidates: Vec<PathBuf>) -> Result<[PathBuf; 6], EnvError> {
    let mut found: [[Vec<PathBuf>; 6]; 3] = Default::default();
    for path in candidates {
        let (Some(stem), Some(ext)) = (path.file_stem(), path.extension()) else {
            continue;
        };
        let (stem, ext) =
            (stem.to_string_lossy().to_ascii_lowercase(), ext.to_string_lossy().to_ascii_lowercase());
        if !EXTENSIONS.contains(&ext.as_str()) {
            continue;
        }
        for (scheme, names) in SCHEMES.iter().enumerate() {
            if let Some(layer) = names.iter().position(|n| *n == stem) {
                found[scheme][layer].push(path.clone());
            }
        }
    }
    let (scheme, faces) = found
        .into_iter()
        .enumerate()
        .max_by_key(|(i, f)| (f.iter().filter(|v| !v.is_empty()).count(), std::cmp::Reverse(*i)))
        .expect("three schemes");
    if faces.iter().all(|v| v.is_empty()) {
        return Err(EnvError::NoFaces { dir: dir.to_path_buf() });
    }
    let mut out: [PathBuf; 6] = Default::default();
    for (layer, mut files) in faces.into_iter().enumerate() {
        let face = Face::ALL[layer];
        match files.len() {
            0 => {
                return Err(EnvError::MissingFace {
                    dir: dir.to_path_buf(),
                    face,
                    expected: SCHEMES[scheme][layer],
                });
            }
            1 => out[layer] = files.remove(0),
            _ => {
                files.sort();
                let names: Vec<String> = files
                    .iter()
                    .map(|p| p.file_name().unwrap_or_default().to_string_lossy().into_owned())
                    .collect();
                return Err(EnvError::AmbiguousFace {
                    dir: dir.to_path_buf(),
                    face,
                    files: names.join(", "),
                });
            }
        }
    }
    Ok(out)
}

/// Load a folder of six face images.
pub fn load_face_folder(dir: &Path, opts: &LoadOptions) -> Result<LoadedEnv, EnvError> {
    let paths = find_faces(dir)?;
    let headers = paths.iter().map(|p| read_header(p, opts)).collect::<Result<Vec<_>, _>>()?;
    faces_to_cube(dir, &headers, dir.display().to_string(), opts)
}

/// Check six faces by their headers (square, all one size, within the budget), then
/// decode them, as many at once as the budget and the cores allow, each straight into
/// its place in the cube (reduced to `--face-size` on the way).
pub(super) fn faces_to_cube(
    what: &Path,
    headers: &[Header<'_>],
    label: String,
    opts: &LoadOptions,
) -> Result<LoadedEnv, EnvError> {
    let first = headers[0].dimensions().0;
    for h in headers {
        let (w, ht) = h.dimensions();
        if w == 0 || ht == 0 {
            return Err(EnvError::Empty { path: h.path().to_path_buf() });
        }
        if w != ht {
            return Err(EnvError::NotSquare { path: h.path().to_path_buf(), width: w, height: ht });
        }
        if w != first {
            return Err(EnvError::FaceSizeMismatch {
                path: h.path().to_path_buf(),
                size: w,
                other: headers[0].path().to_path_buf(),
                other_size: first,
            });
        }
    }
    let hdr = headers.iter().any(Header::is_hdr);
    let size = opts.face_size.unwrap_or(first);
    check_face_size(&label, size, opts)?;
    let per_face = headers.iter().map(Header::decode_bytes).max().unwrap_or(0);
    let plan = Plan::new(what, size, hdr, per_face, opts)?;
    let mut texels = plan.storage();
    let replaced = AtomicU64::new(0);
    let outs = texels.faces(size);
    let mut jobs: Vec<_> = headers.iter().zip(outs).collect();
    for group in jobs.chunks_mut(plan.at_once) {
        group.par_iter_mut().try_for_each(|(header, out)| -> Result<(), EnvError> {
            checkpoint(opts)?;
            let (img, bad) = header.decode(opts)?;
            replaced.fetch_add(bad, Ordering::Relaxed);
            checkpoint(opts)?;
            fill_face(out.take(), &img, Cell::whole(first), size);
            Ok(())
        })?;
    }
    texels.into_loaded(size, label, first, replaced.into_inner())
}

/// Load an environment from files held in memory (picked or dropped in a browser): one
/// image (a cross, a strip or a panorama) or six faces named as in a folder.
pub fn load_files(files: &[(String, Vec<u8>)], opts: &LoadOptions) -> Result<LoadedEnv, EnvError> {
    match files {
        [] => Err(EnvError::NoFiles),
        [(name, bytes)] if crate::load::ktx2::is_ktx2(bytes) => {
            crate::load::ktx2::load_bytes(Path::new(name), bytes, opts)
        }
        [(name, bytes)] => cube_from_header(read_header_bytes(name, bytes, opts)?, opts),
        _ => {
            let set = Path::new("the chosen files");
            let paths = select_faces(set, files.iter().map(|(n, _)| PathBuf::from(n)).collect())?;
            let mut headers = Vec::with_capacity(6);
            for path in &paths {
                let name = path.to_string_lossy();
                let (_, bytes) = files.iter().find(|(n, _)| *n == name).expect("selected from these names");
                headers.push(read_header_bytes(&name, bytes, opts)?);
            }
            let label = paths.iter().map(|p| p.to_string_lossy()).collect::<Vec<_>>().join(", ");
            faces_to_cube(set, &headers, label, opts)
        }
    }
}

/// What a cube of faces of `size` will hold, checked against the budget before anything
/// is allocated, and how many images may be decoded at once.
pub(super) struct Plan {
    hdr: bool,
    n: usize,
    /// Images decoded at the same time (each `per_image` bytes at its peak).
    pub at_once: usize,
}

impl Plan {
    /// `per_image`: the peak bytes of decoding one source image.
    pub fn new(
        what: &Path,
        size: u32,
        hdr: bool,
        per_image: u64,
        opts: &LoadOptions,
    ) -> Result<Plan, EnvError> {
        let cube = cube_bytes(size, hdr);
        let need = cube.saturating_add(per_image);
        if need > opts.memory_budget {
            // The largest power-of-two face size under this one that fits, if any does.
            let fits = (0..size.ilog2())
                .rev()
                .map(|k| 1u32 << k)
                .find(|&s| cube_bytes(s, hdr).saturating_add(per_image) <= opts.memory_budget);
            return Err(over_budget(what, need, opts, fits));
        }
        let spare = (opts.memory_budget - cube) / per_image.max(1);
        let at_once = (spare as usize).clamp(1, rayon::current_num_threads().max(1));
        Ok(Plan { hdr, n: size as usize, at_once })
    }

    /// Zeroed storage for the six faces.
    pub fn storage(&self) -> Texels {
        let len = 6 * self.n * self.n * 4;
        if self.hdr { Texels::Linear(vec![0.0; len]) } else { Texels::Srgb8(vec![0; len]) }
    }
}

/// The bytes a cube's texels take: 4 a texel for LDR, 16 for HDR.
pub(super) fn cube_bytes(size: u32, hdr: bool) -> u64 {
    6 * size as u64 * size as u64 * if hdr { 16 } else { 4 }
}

/// A cube's texels while it is filled.
pub(super) enum Texels {
    Srgb8(Vec<u8>),
    Linear(Vec<f32>),
}

/// One face's slot, handed to the thread that fills it.
pub(super) struct Slot<'a>(Option<FaceOut<'a>>);

impl<'a> Slot<'a> {
    pub fn take(&mut self) -> FaceOut<'a> {
        self.0.take().expect("each face is filled once")
    }
}

impl Texels {
    /// The six faces' slices, in layer order.
    pub fn faces(&mut self, size: u32) -> Vec<Slot<'_>> {
        let face = size as usize * size as usize * 4;
        match self {
            Texels::Srgb8(d) => d.chunks_mut(face).map(|c| Slot(Some(FaceOut::Srgb8(c)))).collect(),
            Texels::Linear(d) => d.chunks_mut(face).map(|c| Slot(Some(FaceOut::Linear(c)))).collect(),
        }
    }

    /// The cube, with notes on what was changed on the way.
    pub fn into_loaded(
        self,
        size: u32,
        label: String,
        source: u32,
        replaced: u64,
    ) -> Result<LoadedEnv, EnvError> {
        let notes = notes(&label, (size != source).then_some((source, size)), replaced);
        let empty = |_| EnvError::Empty { path: PathBuf::from(&label) };
        let cube = match self {
            Texels::Srgb8(d) => CubeMap::from_srgb8(size, d, label.clone()).map_err(empty)?,
            Texels::Linear(d) => CubeMap::from_linear_f32(size, d, label.clone()).map_err(empty)?,
        };
        Ok(LoadedEnv { cube, notes })
    }
}

/// What loading changed, one line each: faces resampled `(from, to)`, texels replaced.
pub(super) fn notes(label: &str, resampled: Option<(u32, u32)>, replaced: u64) -> Vec<String> {
    let mut notes = Vec::new();
    if let Some((from, to)) = resampled {
        notes.push(format!("{label}: faces of {from}x{from} resampled to {to}x{to} while loading"));
    }
    if replaced > 0 {
        notes.push(format!(
            "{label}: {replaced} texel{} {}",
            if replaced == 1 { "" } else { "s" },
            super::decode::OUT_OF_RANGE
        ));
    }
    notes
}
