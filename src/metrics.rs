//! Image error metrics over a pixel mask: RMSE and PSNR in float, maximum
//! and mean absolute error, the share of pixels off by more than 1/255 and
//! 4/255, and FLIP (NVIDIA's reference implementation, `nv-flip`).
//!
//! Images are encoded colors in `[0, 1]`, row-major, as
//! [`ReferenceImage::pixels`] holds them. The mask decides which pixels
//! count: background and silhouettes, where a mesh and the surface it
//! approximates cover different pixels, can be left out.

use glam::{DVec3, Vec4};

use crate::geometry::BACKGROUND;
use crate::reference::ReferenceImage;

/// Which pixels of a `width × height` image are measured.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mask {
    pub width: u32,
    pub height: u32,
    included: Vec<bool>,
}

impl Mask {
    /// Every pixel.
    pub fn all(width: u32, height: u32) -> Self {
        Self::from_fn(width, height, |_, _| true)
    }

    pub fn from_fn(width: u32, height: u32, include: impl Fn(u32, u32) -> bool) -> Self {
        let included = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| include(x, y))
            .collect();
        Self {
            width,
            height,
            included,
        }
    }

    /// Pixels that both images cover, off the silhouettes of either: where a
    /// mesh image and the exact image show the same object, away from the
    /// outline where their coverage differs.
    pub fn interior(a: &ReferenceImage, b: &ReferenceImage) -> Self {
        let inside = |image: &ReferenceImage, x, y| {
            image.object_id(x, y) != BACKGROUND && !image.on_silhouette(x, y)
        };
        Self::from_fn(a.width, a.height, |x, y| {
            inside(a, x, y) && inside(b, x, y) && a.object_id(x, y) == b.object_id(x, y)
        })
    }
}

/// How far a test image is from a reference over a mask. Errors are per
/// channel in encoded units (1 = full scale); shares are fractions of the
/// masked pixels with any channel off by more than the threshold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorMetrics {
    /// Masked pixels measured.
    pub pixels: usize,
    pub rmse: f64,
    /// `10 log10(1 / MSE)` in dB; infinite for identical images.
    pub psnr: f64,
    pub max_abs: f64,
    pub mean_abs: f64,
    pub share_over_1: f64,
    pub share_over_4: f64,
    /// Mean FLIP error over the masked pixels, in `[0, 1]`, of the 8-bit
    /// images (FLIP is defined on LDR sRGB images), at FLIP's default
    /// 67 pixels per degree.
    pub flip: f64,
}

/// Compares `test` with `reference` (both `mask.width × mask.height`).
///
/// # Panics
/// If an image's length does not match the mask.
pub fn compare(test: &[DVec3], reference: &[DVec3], mask: &Mask) -> ErrorMetrics {
    let size = (mask.width * mask.height) as usize;
    assert!(
        test.len() == size && reference.len() == size,
        "images of {} and {} pixels against a {}×{} mask",
        test.len(),
        reference.len(),
        mask.width,
        mask.height
    );
    let flip_map = flip(test, reference, mask.width, mask.height);
    let (mut pixels, mut squares, mut sum, mut max) = (0usize, 0.0, 0.0, 0.0f64);
    let (mut over_1, mut over_4, mut flip_sum) = (0usize, 0usize, 0.0);
    for (i, _) in mask.included.iter().enumerate().filter(|(_, m)| **m) {
        let diff = (test[i] - reference[i]).abs();
        pixels += 1;
        squares += diff.length_squared();
        sum += diff.element_sum();
        let worst = diff.max_element();
        max = max.max(worst);
        over_1 += usize::from(worst > 1.0 / 255.0);
        over_4 += usize::from(worst > 4.0 / 255.0);
        flip_sum += f64::from(flip_map[i]);
    }
    let share = |n: usize| n as f64 / pixels.max(1) as f64;
    let mse = squares / (3 * pixels.max(1)) as f64;
    ErrorMetrics {
        pixels,
        rmse: mse.sqrt(),
        psnr: -10.0 * mse.log10(),
        max_abs: max,
        mean_abs: sum / (3 * pixels.max(1)) as f64,
        share_over_1: share(over_1),
        share_over_4: share(over_4),
        flip: flip_sum / pixels.max(1) as f64,
    }
}

/// FLIP's per-pixel error map of `test` against `reference`.
fn flip(test: &[DVec3], reference: &[DVec3], width: u32, height: u32) -> Vec<f32> {
    let rgb8 = |image: &[DVec3]| {
        let bytes: Vec<u8> = image
            .iter()
            .flat_map(|c| {
                (c.clamp(DVec3::ZERO, DVec3::ONE) * 255.0)
                    .round()
                    .to_array()
            })
            .map(|c| c as u8)
            .collect();
        nv_flip::FlipImageRgb8::with_data(width, height, &bytes)
    };
    nv_flip::flip(
        rgb8(reference),
        rgb8(test),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    )
    .to_vec()
}

/// The colors of a float readback (`Renderer::read_rgba32f`), alpha dropped.
pub fn rgb(pixels: &[Vec4]) -> Vec<DVec3> {
    pixels.iter().map(|p| p.truncate().as_dvec3()).collect()
}

/// The error of each pixel of `exact` against the image `shown` (an 8-bit
/// image `factor` times larger, averaged over each block of `factor²`
/// pixels): the largest channel difference, `None` off the exact surfaces
/// and on their silhouettes, where pixel coverage rather than shading differs.
pub fn error_map(shown: &image::RgbaImage, exact: &ReferenceImage) -> Vec<Option<f64>> {
    let factor = (shown.width() / exact.width.max(1)).max(1);
    let fits = exact.width * factor <= shown.width() && exact.height * factor <= shown.height();
    (0..exact.width * exact.height)
        .map(|i| {
            let (x, y) = (i % exact.width, i / exact.width);
            if !fits || exact.object_id(x, y) == BACKGROUND || exact.on_silhouette(x, y) {
                return None;
            }
            let mut sum = DVec3::ZERO;
            for dy in 0..factor {
                for dx in 0..factor {
                    let p = shown.get_pixel(x * factor + dx, y * factor + dy).0;
                    sum += DVec3::new(p[0].into(), p[1].into(), p[2].into()) / 255.0;
                }
            }
            let mean = sum / f64::from(factor * factor);
            Some((mean - exact.pixel(x, y)).abs().max_element())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(width: u32, height: u32, c: f64) -> Vec<DVec3> {
        vec![DVec3::splat(c); (width * height) as usize]
    }

    #[test]
    fn identical_images_have_no_error() {
        let image: Vec<DVec3> = (0..64 * 64)
            .map(|i| DVec3::new((i % 64) as f64 / 63.0, 0.5, (i / 64) as f64 / 63.0))
            .collect();
        let m = compare(&image, &image, &Mask::all(64, 64));
        assert_eq!(m.pixels, 64 * 64);
        assert_eq!(
            (m.rmse, m.max_abs, m.mean_abs, m.flip),
            (0.0, 0.0, 0.0, 0.0)
        );
        assert_eq!((m.share_over_1, m.share_over_4), (0.0, 0.0));
        assert_eq!(m.psnr, f64::INFINITY);
    }

    #[test]
    fn a_uniform_offset_has_its_known_values() {
        let (a, b) = (flat(32, 32, 0.5), flat(32, 32, 0.6));
        let m = compare(&a, &b, &Mask::all(32, 32));
        assert!((m.rmse - 0.1).abs() < 1e-12, "{m:?}");
        assert!((m.psnr - 20.0).abs() < 1e-9, "{m:?}");
        assert!((m.max_abs - 0.1).abs() < 1e-12 && (m.mean_abs - 0.1).abs() < 1e-12);
        assert_eq!((m.share_over_1, m.share_over_4), (1.0, 1.0));
        // One channel off by 2/255: over 1/255 but not over 4/255.
        let mut c = flat(32, 32, 0.5);
        c[0].y += 2.0 / 255.0;
        let m = compare(&c, &a, &Mask::all(32, 32));
        assert_eq!(m.share_over_1, 1.0 / 1024.0);
        assert_eq!(m.share_over_4, 0.0);
        assert!((m.mean_abs - 2.0 / 255.0 / 3072.0).abs() < 1e-15);
    }

    #[test]
    fn flip_grows_with_the_difference_and_is_bounded() {
        let mask = Mask::all(32, 32);
        let black = flat(32, 32, 0.0);
        let small = compare(&flat(32, 32, 0.05), &black, &mask).flip;
        let large = compare(&flat(32, 32, 0.5), &black, &mask).flip;
        let white = compare(&flat(32, 32, 1.0), &black, &mask).flip;
        assert!(
            0.0 < small && small < large && large < white,
            "{small} {large} {white}"
        );
        assert!(white <= 1.0, "{white}");
        // FLIP is symmetric in its color term for uniform images.
        let back = compare(&black, &flat(32, 32, 0.5), &mask).flip;
        assert!((back - large).abs() < 1e-6, "{back} {large}");
    }

    #[test]
    fn the_mask_leaves_pixels_out() {
        let (mut a, b) = (flat(8, 8, 0.5), flat(8, 8, 0.5));
        a[0] = DVec3::ONE;
        let everything = compare(&a, &b, &Mask::all(8, 8));
        assert_eq!(everything.max_abs, 0.5);
        let mask = Mask::from_fn(8, 8, |x, y| (x, y) != (0, 0));
        let masked = compare(&a, &b, &mask);
        assert_eq!((masked.pixels, masked.max_abs, masked.rmse), (63, 0.0, 0.0));
    }
}
