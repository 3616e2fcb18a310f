//! The one image every global method makes: linear radiance per pixel,
//! before clamping, with how uncertain each pixel's mean is, how passes
//! merge, and how it is shown (SPEC.md section 5).

use glam::DVec3;

use crate::geometry::BACKGROUND;
use crate::scene::OutputEncoding;
use crate::shading::{encode_output, saturate};

/// A traced image, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// The mean linear radiance per pixel.
    pub pixels: Vec<DVec3>,
    /// Per pixel and channel, the estimated variance of the mean (the
    /// samples' variance over their count; 0 with one sample).
    pub variances: Vec<DVec3>,
    /// The object the pixel's first camera ray that hit something hit
    /// ([`BACKGROUND`] where every sample missed); `None` where the method
    /// does not keep it (path tracing, whose samples spread over the pixel:
    /// `raytrace::coverage` gives the mask of its centers).
    pub object_ids: Option<Vec<u32>>,
    /// Samples per pixel.
    pub samples: u32,
    /// Rays cast: camera, bounce, shadow, mirror, glass and gather.
    pub rays: u64,
}

impl Image {
    pub fn pixel(&self, x: u32, y: u32) -> DVec3 {
        self.pixels[(y * self.width + x) as usize]
    }

    /// The object pixel `(x, y)` shows, where the method keeps it.
    pub fn object_id(&self, x: u32, y: u32) -> Option<u32> {
        let ids = self.object_ids.as_ref()?;
        Some(ids[(y * self.width + x) as usize])
    }

    /// Adds the samples of `other`, an image of the same scene and size
    /// from other samples (another pass): the mean and variance of all of
    /// them, to rounding as if they had been taken in one render.
    pub fn merge(&mut self, other: &Image) {
        assert_eq!(
            (self.width, self.height),
            (other.width, other.height),
            "passes of one image"
        );
        let (n1, n2) = (f64::from(self.samples), f64::from(other.samples));
        let n = n1 + n2;
        // The sum of squares each mean and variance stand for.
        let squares =
            |mean: DVec3, variance: DVec3, n: f64| n * (variance * (n - 1.0) + mean * mean);
        for i in 0..self.pixels.len() {
            let (m1, m2) = (self.pixels[i], other.pixels[i]);
            let mean = (m1 * n1 + m2 * n2) / n;
            let sum = squares(m1, self.variances[i], n1) + squares(m2, other.variances[i], n2);
            self.pixels[i] = mean;
            self.variances[i] = ((sum / n - mean * mean) / (n - 1.0)).max(DVec3::ZERO);
        }
        self.samples += other.samples;
        self.rays += other.rays;
    }

    /// The estimated standard error of a pixel's mean, root mean square
    /// over the pixels and channels.
    pub fn standard_error(&self) -> f64 {
        let sum: f64 = self.variances.iter().map(|v| v.element_sum()).sum();
        (sum / (3 * self.variances.len().max(1)) as f64).sqrt()
    }

    /// What the display shows, by [`encoded`]; every pixel encoded where the
    /// image keeps no objects.
    pub fn encoded(&self, encoding: OutputEncoding) -> Vec<DVec3> {
        match &self.object_ids {
            Some(ids) => encoded(&self.pixels, ids, encoding),
            None => (self.pixels.iter())
                .map(|&c| encode_output(saturate(c), encoding))
                .collect(),
        }
    }
}

/// What the display shows of a traced image (SPEC.md section 5): each
/// pixel clamped and encoded; where `object_ids` says the pixel shows the
/// background, as in the local modes, clamped only.
pub fn encoded(pixels: &[DVec3], object_ids: &[u32], encoding: OutputEncoding) -> Vec<DVec3> {
    (pixels.iter().zip(object_ids))
        .map(|(&c, &id)| match id {
            BACKGROUND => saturate(c),
            _ => encode_output(saturate(c), encoding),
        })
        .collect()
}

/// A pixel's samples as they are taken: their sum and sum of squares.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PixelSamples {
    sum: DVec3,
    squares: DVec3,
}

impl PixelSamples {
    pub(crate) fn add(&mut self, c: DVec3) {
        self.sum += c;
        self.squares += c * c;
    }

    /// The mean of `count` samples and the estimated variance of that mean
    /// (0 for one sample).
    pub(crate) fn mean_and_variance(&self, count: u32) -> (DVec3, DVec3) {
        let n = f64::from(count);
        let mean = self.sum / n;
        let variance = if count > 1 {
            ((self.squares / n - mean * mean) / (n - 1.0)).max(DVec3::ZERO)
        } else {
            DVec3::ZERO
        };
        (mean, variance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_background_is_clamped_and_only_the_scene_encoded() {
        let pixels = vec![DVec3::splat(0.25), DVec3::splat(2.0)];
        let image = Image {
            width: 2,
            height: 1,
            pixels: pixels.clone(),
            variances: vec![DVec3::ZERO; 2],
            object_ids: Some(vec![0, BACKGROUND]),
            samples: 1,
            rays: 2,
        };
        let shown = image.encoded(OutputEncoding::Srgb);
        assert_eq!(
            shown[0],
            encode_output(DVec3::splat(0.25), OutputEncoding::Srgb)
        );
        assert_eq!(shown[1], DVec3::ONE);
        let no_objects = Image {
            object_ids: None,
            ..image
        };
        assert_eq!(no_objects.encoded(OutputEncoding::Srgb)[0], shown[0]);
        assert_eq!(no_objects.object_id(0, 0), None);
    }
}
