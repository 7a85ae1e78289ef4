//! Single-image layouts: horizontal and vertical crosses and strips, detected by aspect
//! ratio, cut into faces on load and put back together for output
//! ([`CubeMap::to_layout_image`]).

use super::*;
use faces::{Plan, notes};
use rayon::prelude::*;
use resample::{Cell, fill_face};

/// How a single image holds the six faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Layout {
    /// 4 × 3 faces: `+Y` above `+Z`; the middle row `−X +Z +X −Z`; `−Y` below `+Z`.
    HorizontalCross,
    /// 3 × 4 faces: as the horizontal cross, with `−Z` under `−Y`, turned 180°.
    VerticalCross,
    /// 6 × 1 faces in layer order `+X −X +Y −Y +Z −Z`.
    HorizontalStrip,
    /// 1 × 6 faces in layer order, top to bottom.
    VerticalStrip,
    /// A 2:1 latitude-longitude panorama; its centre column faces world −Z.
    Equirect,
}

impl Layout {
    /// All layouts.
    pub const ALL: [Layout; 5] = [
        Layout::HorizontalCross,
        Layout::VerticalCross,
        Layout::HorizontalStrip,
        Layout::VerticalStrip,
        Layout::Equirect,
    ];

    /// The layout whose aspect ratio `width:height` matches exactly.
    pub fn detect(width: u32, height: u32) -> Option<Layout> {
        Layout::ALL.into_iter().find(|l| l.face_size(width, height).is_some())
    }

    /// The face size a `width × height` image of this layout has, if it fits. For a
    /// panorama this is the default face size of the converted cube, `width / 4`.
    pub fn face_size(self, width: u32, height: u32) -> Option<u32> {
        let (w, h) = (width as u64, height as u64);
        if w == 0 || h == 0 {
            return None;
        }
        let (gw, gh) = self.grid();
        let fits = w * gh == h * gw && w % gw == 0;
        match self {
            Layout::Equirect if fits => Some((width / 4).max(1)),
            Layout::Equirect => None,
            _ if fits => Some(width / gw as u32),
            _ => None,
        }
    }

    /// Width and height in faces (2 × 1 for a panorama, its aspect ratio).
    /// The size in pixels of an image of this layout for faces of `size` (a panorama's
    /// width is its own, `panorama_width`).
    pub fn image_size(self, size: u32, panorama_width: u32) -> (u64, u64) {
        match self {
            Layout::Equirect => (panorama_width as u64, (panorama_width / 2).max(1) as u64),
            l => {
                let (gw, gh) = l.grid();
                (gw * size as u64, gh * size as u64)
            }
        }
    }

    fn grid(self) -> (u64, u64) {
        match self {
            Layout::HorizontalCross => (4, 3),
            Layout::VerticalCross => (3, 4),
            Layout::HorizontalStrip => (6, 1),
            Layout::VerticalStrip => (1, 6),
            Layout::Equirect => (2, 1),
        }
    }

    fn aspect(self) -> &'static str {
        match self {
            Layout::HorizontalCross => "4:3",
            Layout::VerticalCross => "3:4",
            Layout::HorizontalStrip => "6:1",
            Layout::VerticalStrip => "1:6",
            Layout::Equirect => "2:1",
        }
    }

    /// Where each face sits, in face units, and whether it is turned 180°. `None` for a
    /// panorama.
    pub fn cells(self) -> Option<[(u32, u32, bool); 6]> {
        // Indexed by layer: +X, −X, +Y, −Y, +Z, −Z.
        match self {
            Layout::HorizontalCross => Some([
                (2, 1, false),
                (0, 1, false),
                (1, 0, false),
                (1, 2, false),
                (1, 1, false),
                (3, 1, false),
            ]),
            Layout::VerticalCross => Some([
                (2, 1, false),
                (0, 1, false),
                (1, 0, false),
                (1, 2, false),
                (1, 1, false),
                (1, 3, true),
            ]),
            Layout::HorizontalStrip => Some(std::array::from_fn(|i| (i as u32, 0, false))),
            Layout::VerticalStrip => Some(std::array::from_fn(|i| (0, i as u32, false))),
            Layout::Equirect => None,
        }
    }
}

impl std::fmt::Display for Layout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Layout::HorizontalCross => "horizontal cross",
            Layout::VerticalCross => "vertical cross",
            Layout::HorizontalStrip => "horizontal strip",
            Layout::VerticalStrip => "vertical strip",
            Layout::Equirect => "equirectangular panorama",
        })
    }
}

/// Load one image holding all six faces, or a panorama.
pub fn load_single_image(path: &Path, opts: &LoadOptions) -> Result<LoadedEnv, EnvError> {
    cube_from_header(read_header(path, opts)?, opts)
}

/// Split a single image by its layout (detected, or forced in `opts`): the layout, the
/// face size and the budget are checked from the header, before the pixels are decoded.
pub(super) fn cube_from_header(header: Header<'_>, opts: &LoadOptions) -> Result<LoadedEnv, EnvError> {
    let path = header.path().to_path_buf();
    let (w, h) = header.dimensions();
    if w == 0 || h == 0 {
        return Err(EnvError::Empty { path });
    }
    let layout = match opts.layout {
        Some(l) => {
            if l.face_size(w, h).is_none() {
                return Err(EnvError::LayoutMismatch {
                    path,
                    width: w,
                    height: h,
                    layout: l,
                    needs: l.aspect(),
                });
            }
            l
        }
        None => Layout::detect(w, h).ok_or_else(|| EnvError::BadAspect {
            path: path.clone(),
            width: w,
            height: h,
        })?,
    };
    let label = path.display().to_string();
    let hdr = header.is_hdr();
    let source = layout.face_size(w, h).expect("layout fits");
    let size = opts.face_size.unwrap_or(source);
    check_face_size(&label, size, opts)?;
    let plan = Plan::new(&path, size, hdr, header.decode_bytes(), opts)?;
    checkpoint(opts)?;
    let (img, replaced) = header.decode(opts)?;
    checkpoint(opts)?;
    let Some(cells) = layout.cells() else {
        let cube = equirect_to_cube(&img, size, label.clone());
        return Ok(LoadedEnv { notes: notes(&label, None, replaced), cube });
    };
    let mut texels = plan.storage();
    texels.faces(size).into_par_iter().enumerate().for_each(|(layer, mut slot)| {
        let (cx, cy, turned) = cells[layer];
        let cell = Cell { x: cx * source, y: cy * source, size: source, turned };
        fill_face(slot.take(), &img, cell, size);
    });
    texels.into_loaded(size, label, source, replaced)
}

impl CubeMap {
    /// Write this cube map into one image of `layout` (cells outside the cross are
    /// transparent black). LDR maps give an 8-bit RGBA image of the sRGB codes, HDR maps
    /// a linear float one. A panorama layout is not supported: `None`.
    pub fn to_layout_image(&self, layout: Layout) -> Option<DynamicImage> {
        let cells = layout.cells()?;
        let size = self.size();
        let (gw, gh) = layout.grid();
        let (w, h) = (gw as u32 * size, gh as u32 * size);
        let place = |layer: usize, x: u32, y: u32| {
            let (cx, cy, turned) = cells[layer];
            let (x, y) = if turned { (size - 1 - x, size - 1 - y) } else { (x, y) };
            (cx * size + x, cy * size + y)
        };
        let n = size as usize;
        Some(if !self.is_hdr() {
            let mut out = image::RgbaImage::new(w, h);
            for face in Face::ALL {
                let data = self.face_srgb8(face).expect("ldr");
                for y in 0..size {
                    for x in 0..size {
                        let i = (y as usize * n + x as usize) * 4;
                        let (px, py) = place(face.layer(), x, y);
                        out.put_pixel(px, py, image::Rgba([data[i], data[i + 1], data[i + 2], data[i + 3]]));
                    }
                }
            }
            DynamicImage::ImageRgba8(out)
        } else {
            let mut out = image::Rgba32FImage::new(w, h);
            for face in Face::ALL {
                for y in 0..size {
                    for x in 0..size {
                        let c = self.texel(face, x, y);
                        let (px, py) = place(face.layer(), x, y);
                        out.put_pixel(px, py, image::Rgba([c.x, c.y, c.z, 1.0]));
                    }
                }
            }
            DynamicImage::ImageRgba32F(out)
        })
    }

    /// One face as an 8-bit sRGB image (HDR faces are clamped), for looking at.
    pub fn face_image(&self, face: Face) -> image::RgbaImage {
        let size = self.size();
        image::RgbaImage::from_fn(size, size, |x, y| {
            let [r, g, b] = linear_to_srgb8(self.texel(face, x, y));
            image::Rgba([r, g, b, 255])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_detection() {
        assert_eq!(Layout::detect(1024, 768), Some(Layout::HorizontalCross));
        assert_eq!(Layout::detect(768, 1024), Some(Layout::VerticalCross));
        assert_eq!(Layout::detect(1536, 256), Some(Layout::HorizontalStrip));
        assert_eq!(Layout::detect(256, 1536), Some(Layout::VerticalStrip));
        assert_eq!(Layout::detect(1024, 512), Some(Layout::Equirect));
        assert_eq!(Layout::detect(1000, 512), None);
        assert_eq!(Layout::detect(0, 0), None);
        assert_eq!(Layout::HorizontalCross.face_size(1024, 768), Some(256));
        assert_eq!(Layout::Equirect.face_size(1024, 512), Some(256));
    }
}
