//! Per-point values a `Text File` discretization may carry after `x y z block volume`: the
//! point time and three local angles (DLR's Peridigm fork, PeriHub/Peridigm
//! `src/io/discretization/Peridigm_TextFileDiscretization.cpp`, fields `Point_Time` and
//! `Local_Angles`). Models that read orientations (`Linear Elastic Correspondence`) rotate
//! their stiffness by the angles; the output writes both.
use bevy_ecs::prelude::*;

/// Point time and local angles (degrees, about x, then y, then z), one entry per point, or
/// empty vectors where the discretization has none (the fork's zeros).
#[derive(Resource, Debug, Default, Clone, PartialEq)]
pub struct PointOrientation {
    /// `Local_Angles` [α_x, α_y, α_z] in degrees.
    pub angles: Vec<[f64; 3]>,
    /// `Point_Time`.
    pub time: Vec<f64>,
}

impl PointOrientation {
    /// The angles of point `i` (zero where none were given).
    #[inline]
    pub fn angles_of(&self, i: usize) -> [f64; 3] {
        self.angles.get(i).copied().unwrap_or([0.0; 3])
    }

    /// The point time of point `i` (zero where none was given).
    #[inline]
    pub fn time_of(&self, i: usize) -> f64 {
        self.time.get(i).copied().unwrap_or(0.0)
    }

    /// Whether any point has a non-zero angle.
    pub fn has_angles(&self) -> bool {
        self.angles.iter().any(|a| a.iter().any(|&v| v != 0.0))
    }

    /// The values of the points `take(l)` for l in 0..n (a rank's share of the points).
    pub fn select(&self, n: usize, take: impl Fn(usize) -> usize) -> Self {
        PointOrientation {
            angles: if self.angles.is_empty() {
                Vec::new()
            } else {
                (0..n).map(|l| self.angles[take(l)]).collect()
            },
            time: if self.time.is_empty() {
                Vec::new()
            } else {
                (0..n).map(|l| self.time[take(l)]).collect()
            },
        }
    }
}

/// The rotation R = R_x(α_x) R_y(α_y) R_z(α_z) of angles in degrees, row-major (fork
/// `src/utilities/matrices.cxx` `createRotationMatrix`, which multiplies in this order).
pub fn rotation_matrix(angles: [f64; 3]) -> [f64; 9] {
    let rad = angles.map(|a| a * std::f64::consts::PI / 180.0);
    let (sx, cx) = rad[0].sin_cos();
    let (sy, cy) = rad[1].sin_cos();
    let (sz, cz) = rad[2].sin_cos();
    let rx = [1.0, 0.0, 0.0, 0.0, cx, -sx, 0.0, sx, cx];
    let ry = [cy, 0.0, sy, 0.0, 1.0, 0.0, -sy, 0.0, cy];
    let rz = [cz, -sz, 0.0, sz, cz, 0.0, 0.0, 0.0, 1.0];
    mul(&mul(&rx, &ry), &rz)
}

fn mul(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    let mut r = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_about_z_by_90_degrees_maps_x_to_y() {
        let r = rotation_matrix([0.0, 0.0, 90.0]);
        // First column R e_x = e_y.
        assert!((r[0]).abs() < 1e-15 && (r[3] - 1.0).abs() < 1e-15 && r[6].abs() < 1e-15);
    }

    #[test]
    fn rotations_compose_x_then_y_then_z() {
        let r = rotation_matrix([90.0, 90.0, 0.0]);
        // R_x(90) R_y(90) e_z = R_x(90) e_x = e_x.
        assert!((r[2] - 1.0).abs() < 1e-15, "{r:?}");
        assert!(r[5].abs() < 1e-15 && r[8].abs() < 1e-15, "{r:?}");
    }
}
