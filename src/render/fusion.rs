//! Two exposures of a two-sided sheet made one image (docs/physics.md §17): pixel by pixel
//! a weighted sum F = a₁ I₁ + a₂ I₂, with the weights of the sum (1, 1), of the mean
//! (½, ½), or of the local contrast of each exposure (eq. (82)).

use crate::physics::sheet::Fusion;

/// Per pixel, the weights (a₁, a₂) of two exposures `i1`, `i2` of `width` × `height`
/// pixels under `fusion` (not [`Fusion::Simultaneous`], which has one exposure).
pub fn weights(fusion: Fusion, i1: &[f32], i2: &[f32], width: usize) -> Vec<(f64, f64)> {
    match fusion {
        Fusion::Simultaneous | Fusion::Sum => vec![(1.0, 1.0); i1.len()],
        Fusion::Mean => vec![(0.5, 0.5); i1.len()],
        Fusion::Contrast { sigma_px } => {
            let c1 = contrast(i1, width, sigma_px);
            let c2 = contrast(i2, width, sigma_px);
            c1.iter()
                .zip(&c2)
                .map(|(&a, &b)| {
                    let t = a + b;
                    if t > 0.0 {
                        (a / t, b / t)
                    } else {
                        (0.5, 0.5)
                    }
                })
                .collect()
        }
    }
}

/// F = a₁ I₁ + a₂ I₂ pixel by pixel.
pub fn apply(w: &[(f64, f64)], i1: &[f32], i2: &[f32]) -> Vec<f32> {
    w.iter()
        .zip(i1.iter().zip(i2))
        .map(|(&(a, b), (&x, &y))| (a * x as f64 + b * y as f64) as f32)
        .collect()
}

/// The local contrast c = G_{2σ} ∗ (I − G_σ ∗ I)² of an image of rows `width` long:
/// the energy of its detail finer than σ, averaged over 2σ (eq. (82)).
fn contrast(img: &[f32], width: usize, sigma: f64) -> Vec<f64> {
    let i: Vec<f64> = img.iter().map(|&v| v as f64).collect();
    let blurred = blur(&i, width, sigma);
    let detail: Vec<f64> = i
        .iter()
        .zip(&blurred)
        .map(|(a, b)| (a - b) * (a - b))
        .collect();
    blur(&detail, width, 2.0 * sigma)
}

/// A separable Gaussian blur of standard deviation `sigma` pixels, truncated at 3σ and
/// renormalised at the image's edges (each output a weighted mean of pixels inside it).
fn blur(img: &[f64], width: usize, sigma: f64) -> Vec<f64> {
    if width == 0 || img.is_empty() {
        return img.to_vec();
    }
    let height = img.len() / width;
    let r = (3.0 * sigma).ceil() as isize;
    let kernel: Vec<f64> = (-r..=r)
        .map(|d| (-(d * d) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let pass = |src: &[f64], along_x: bool| -> Vec<f64> {
        let mut out = vec![0.0; src.len()];
        for row in 0..height {
            for col in 0..width {
                let (mut s, mut wsum) = (0.0, 0.0);
                for (k, w) in kernel.iter().enumerate() {
                    let d = k as isize - r;
                    let (c, rr) = if along_x {
                        (col as isize + d, row as isize)
                    } else {
                        (col as isize, row as isize + d)
                    };
                    if c < 0 || rr < 0 || c >= width as isize || rr >= height as isize {
                        continue;
                    }
                    s += w * src[rr as usize * width + c as usize];
                    wsum += w;
                }
                out[row * width + col] = s / wsum;
            }
        }
        out
    };
    pass(&pass(img, true), false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sum_and_mean_weigh_every_pixel_alike_and_weights_add_to_one_for_contrast() {
        let (w, h) = (16, 12);
        let flat = vec![3.0f32; w * h];
        // stripes: detail along x everywhere
        let stripes: Vec<f32> = (0..w * h).map(|i| ((i % w) % 2) as f32 * 6.0).collect();
        let sum = apply(&weights(Fusion::Sum, &flat, &stripes, w), &flat, &stripes);
        assert_eq!(sum[5], 3.0 + stripes[5]);
        let mean = apply(&weights(Fusion::Mean, &flat, &stripes, w), &flat, &stripes);
        assert_eq!(mean[5], (3.0 + stripes[5]) / 2.0);
        let c = weights(Fusion::Contrast { sigma_px: 1.0 }, &flat, &stripes, w);
        for &(a, b) in &c {
            assert!((a + b - 1.0).abs() < 1e-12);
            // a flat image has no contrast: the striped one takes the whole weight
            assert!(a.abs() < 1e-12, "{a}");
        }
        // two flat images: no contrast anywhere, the mean
        let c = weights(Fusion::Contrast { sigma_px: 1.0 }, &flat, &flat, w);
        assert!(c.iter().all(|&p| p == (0.5, 0.5)));
    }

    #[test]
    fn contrast_fusion_keeps_each_half_from_the_sharper_exposure() {
        // exposure 1 sharp on the left half and blurred (flat) on the right, exposure 2 the
        // reverse: the fused image follows the sharp one in each half's interior
        let (w, h) = (64, 8);
        let pattern = |x: usize| if x % 4 < 2 { 10.0f32 } else { 0.0 };
        let i1: Vec<f32> = (0..w * h)
            .map(|i| if i % w < w / 2 { pattern(i % w) } else { 5.0 })
            .collect();
        let i2: Vec<f32> = (0..w * h)
            .map(|i| if i % w >= w / 2 { pattern(i % w) } else { 5.0 })
            .collect();
        let wts = weights(Fusion::Contrast { sigma_px: 1.0 }, &i1, &i2, w);
        let f = apply(&wts, &i1, &i2);
        for row in 0..h {
            for x in [4, 5, 6, 7] {
                let i = row * w + x;
                assert!(
                    (f[i] - i1[i]).abs() < 0.05 * 10.0,
                    "{x}: {} {}",
                    f[i],
                    i1[i]
                );
                let j = row * w + w - 1 - x;
                assert!(
                    (f[j] - i2[j]).abs() < 0.05 * 10.0,
                    "{x}: {} {}",
                    f[j],
                    i2[j]
                );
            }
        }
    }
}
