//! Six faces: a folder of files named by one of the naming schemes, or six files held in
//! memory (the browser), checked to be square, of one size and of one kind.

use super::*;

/// The accepted face names, in layer order, for each naming scheme.
pub(super) const SCHEMES: [[&str; 6]; 3] = [
    ["posx", "negx", "posy", "negy", "posz", "negz"],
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
pub fn load_face_folder(dir: &Path, opts: &LoadOptions) -> Result<CubeMap, EnvError> {
    let paths = find_faces(dir)?;
    let mut faces = Vec::with_capacity(6);
    for path in &paths {
        faces.push(decode_image(path, opts)?);
    }
    faces_to_cube(&paths, faces, dir.display().to_string())
}

/// Check six decoded faces (square, all one size) and build the cube.
pub(super) fn faces_to_cube(
    paths: &[PathBuf; 6],
    faces: Vec<Decoded>,
    label: String,
) -> Result<CubeMap, EnvError> {
    let first_size = faces[0].dimensions().0;
    for (path, img) in paths.iter().zip(&faces) {
        let (w, h) = img.dimensions();
        if w == 0 || h == 0 {
            return Err(EnvError::Empty { path: path.clone() });
        }
        if w != h {
            return Err(EnvError::NotSquare { path: path.clone(), width: w, height: h });
        }
        if w != first_size {
            return Err(EnvError::FaceSizeMismatch {
                path: path.clone(),
                size: w,
                other: paths[0].clone(),
                other_size: first_size,
            });
        }
    }
    assemble(first_size, label, |layer, x, y| (&faces[layer], x, y))
}

/// Load an environment from files held in memory (picked or dropped in a browser): one
/// image (a cross, a strip or a panorama) or six faces named as in a folder.
pub fn load_files(files: &[(String, Vec<u8>)], opts: &LoadOptions) -> Result<CubeMap, EnvError> {
    match files {
        [] => Err(EnvError::NoFiles),
        [(name, bytes)] => cube_from_image(decode_image_bytes(name, bytes, opts)?, Path::new(name), opts),
        _ => {
            let set = Path::new("the chosen files");
            let paths = select_faces(set, files.iter().map(|(n, _)| PathBuf::from(n)).collect())?;
            let mut faces = Vec::with_capacity(6);
            for path in &paths {
                let name = path.to_string_lossy();
                let (_, bytes) = files.iter().find(|(n, _)| *n == name).expect("selected from these names");
                faces.push(decode_image_bytes(&name, bytes, opts)?);
            }
            let label = paths.iter().map(|p| p.to_string_lossy()).collect::<Vec<_>>().join(", ");
            faces_to_cube(&paths, faces, label)
        }
    }
}

/// Build a cube map from a texel source: `src(layer, x, y)` names the image and pixel
/// holding that face texel. The result is HDR if any source image is.
pub(super) fn assemble<'a>(
    size: u32,
    label: String,
    src: impl Fn(usize, u32, u32) -> (&'a Decoded, u32, u32),
) -> Result<CubeMap, EnvError> {
    // Callers check sizes first; an empty cube is an error here too, never a panic.
    let empty = |_| EnvError::Empty { path: PathBuf::from(&label) };
    if size == 0 {
        return Err(empty(()));
    }
    let hdr = (0..6).any(|l| matches!(src(l, 0, 0).0, Decoded::Hdr(_)));
    let n = size as usize;
    if hdr {
        let mut data = Vec::with_capacity(6 * n * n * 4);
        for layer in 0..6 {
            for y in 0..size {
                for x in 0..size {
                    let (img, sx, sy) = src(layer, x, y);
                    data.extend_from_slice(&img.linear(sx, sy).extend(1.0).to_array());
                }
            }
        }
        CubeMap::from_linear_f32(size, data, label.clone()).map_err(|_| empty(()))
    } else {
        let mut data = Vec::with_capacity(6 * n * n * 4);
        for layer in 0..6 {
            for y in 0..size {
                for x in 0..size {
                    let (img, sx, sy) = src(layer, x, y);
                    let Decoded::Ldr(i) = img else { unreachable!("checked above") };
                    let p = i.get_pixel(sx, sy).0;
                    data.extend_from_slice(&[p[0], p[1], p[2], 255]);
                }
            }
        }
        CubeMap::from_srgb8(size, data, label.clone()).map_err(|_| empty(()))
    }
}
