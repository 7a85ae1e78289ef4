//! Writing one face of a cube from a decoded image: a plain copy when the sizes agree,
//! otherwise an area average in linear light (each face texel the mean of the image
//! pixels it covers), which is how `--face-size` reduces a face set or a cross while it
//! loads: one face decoded at a time, never the whole set at full size.

use super::*;
use crate::color::linear_to_srgb8_channel;
use rayon::prelude::*;

/// Where one face's texels go: a face-sized slice of the cube's storage.
pub(super) enum FaceOut<'a> {
    /// 8-bit sRGB RGBA.
    Srgb8(&'a mut [u8]),
    /// Linear RGBA.
    Linear(&'a mut [f32]),
}

/// A square cell of a decoded image: its top-left corner, its size, and whether it is
/// stored turned by 180° (the −Z face of a vertical cross).
#[derive(Clone, Copy, Debug)]
pub(super) struct Cell {
    pub x: u32,
    pub y: u32,
    pub size: u32,
    pub turned: bool,
}

impl Cell {
    /// A whole square image.
    pub fn whole(size: u32) -> Cell {
        Cell { x: 0, y: 0, size, turned: false }
    }

    /// The image pixel holding the cell's texel `(x, y)`.
    #[inline]
    fn pixel(&self, x: u32, y: u32) -> (u32, u32) {
        let n = self.size - 1;
        let (x, y) = if self.turned { (n - x, n - y) } else { (x, y) };
        (self.x + x, self.y + y)
    }
}

/// Fill a face of `s × s` texels from `cell` of `img`.
pub(super) fn fill_face(out: FaceOut<'_>, img: &Decoded, cell: Cell, s: u32) {
    if cell.size == s {
        copy_face(out, img, cell);
    } else {
        resample_face(out, img, cell, s);
    }
}

fn copy_face(out: FaceOut<'_>, img: &Decoded, cell: Cell) {
    let n = cell.size as usize;
    match (out, img) {
        (FaceOut::Srgb8(out), Decoded::Ldr(i)) => {
            out.par_chunks_mut(n * 4).enumerate().for_each(|(y, row)| {
                for (x, px) in row.chunks_exact_mut(4).enumerate() {
                    let (sx, sy) = cell.pixel(x as u32, y as u32);
                    let p = i.get_pixel(sx, sy).0;
                    px.copy_from_slice(&[p[0], p[1], p[2], 255]);
                }
            });
        }
        (FaceOut::Linear(out), img) => {
            out.par_chunks_mut(n * 4).enumerate().for_each(|(y, row)| {
                for (x, px) in row.chunks_exact_mut(4).enumerate() {
                    let (sx, sy) = cell.pixel(x as u32, y as u32);
                    px.copy_from_slice(&img.linear(sx, sy).extend(1.0).to_array());
                }
            });
        }
        (FaceOut::Srgb8(_), Decoded::Hdr(_)) => unreachable!("a cube with an HDR face is stored as floats"),
    }
}

/// For each output texel along one axis: the first source pixel and the weights of the
/// pixels it covers (summing to 1).
fn axis_weights(n: u32, s: u32) -> Vec<(u32, Vec<f32>)> {
    let scale = n as f64 / s as f64;
    (0..s)
        .map(|i| {
            let (lo, hi) = (i as f64 * scale, (i + 1) as f64 * scale);
            let first = lo.floor() as u32;
            let last = (hi.ceil() as u32).min(n).max(first + 1);
            let w = (first..last)
                .map(|j| ((hi.min(j as f64 + 1.0) - lo.max(j as f64)) / (hi - lo)) as f32)
                .collect();
            (first, w)
        })
        .collect()
}

fn resample_face(out: FaceOut<'_>, img: &Decoded, cell: Cell, s: u32) {
    let weights = axis_weights(cell.size, s);
    let row = |y: usize| -> Vec<Vec3> {
        let (y0, wy) = &weights[y];
        let mut acc = vec![Vec3::ZERO; s as usize];
        for (dy, &w) in wy.iter().enumerate() {
            let sy = *y0 + dy as u32;
            for (x, (x0, wx)) in weights.iter().enumerate() {
                let mut sum = Vec3::ZERO;
                for (dx, &v) in wx.iter().enumerate() {
                    let (px, py) = cell.pixel(*x0 + dx as u32, sy);
                    sum += img.linear(px, py) * v;
                }
                acc[x] += sum * w;
            }
        }
        acc
    };
    let n = s as usize;
    match out {
        FaceOut::Srgb8(out) => out.par_chunks_mut(n * 4).enumerate().for_each(|(y, dst)| {
            for (px, c) in dst.chunks_exact_mut(4).zip(row(y)) {
                let e = linear_to_srgb8_channel;
                px.copy_from_slice(&[e(c.x), e(c.y), e(c.z), 255]);
            }
        }),
        FaceOut::Linear(out) => out.par_chunks_mut(n * 4).enumerate().for_each(|(y, dst)| {
            for (px, c) in dst.chunks_exact_mut(4).zip(row(y)) {
                px.copy_from_slice(&c.extend(1.0).to_array());
            }
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_cover_each_output_texel_once() {
        for (n, s) in [(8, 4), (7, 3), (3, 7), (4096, 1000), (5, 5)] {
            let w = axis_weights(n, s);
            assert_eq!(w.len(), s as usize);
            for (first, ws) in &w {
                assert!(*first as usize + ws.len() <= n as usize);
                assert!((ws.iter().sum::<f32>() - 1.0).abs() < 1e-4, "{n}->{s}: {ws:?}");
            }
        }
        assert_eq!(axis_weights(4, 2), vec![(0, vec![0.5, 0.5]), (2, vec![0.5, 0.5])]);
    }

    #[test]
    fn halving_averages_in_linear_light() {
        // A 2x2 checker of black and white becomes one texel of linear 0.5 (sRGB code 188),
        // not the code average 128.
        let img = image::RgbaImage::from_fn(2, 2, |x, y| {
            let v = if (x + y) % 2 == 0 { 255 } else { 0 };
            image::Rgba([v, v, v, 255])
        });
        let mut out = [0u8; 4];
        fill_face(FaceOut::Srgb8(&mut out), &Decoded::Ldr(img), Cell::whole(2), 1);
        assert_eq!(out, [188, 188, 188, 255]);
    }

    #[test]
    fn a_turned_cell_is_read_backwards() {
        let img = image::Rgba32FImage::from_fn(4, 2, |x, y| image::Rgba([x as f32, y as f32, 0.0, 1.0]));
        let mut out = [0f32; 16];
        let cell = Cell { x: 2, y: 0, size: 2, turned: true };
        fill_face(FaceOut::Linear(&mut out), &Decoded::Hdr(img), cell, 2);
        // Texel (0, 0) is image pixel (3, 1); texel (1, 1) is (2, 0).
        assert_eq!(&out[0..2], &[3.0, 1.0]);
        assert_eq!(&out[12..14], &[2.0, 0.0]);
    }
}
