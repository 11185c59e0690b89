//! Elastic constants from any two of K, G, E, ν (Peridigm `src/materials/Peridigm_Material.cpp`,
//! `calculateBulkModulus` / `calculateShearModulus`; spec §3.0).

/// In-plane condition that changes the bulk modulus derived from (E, ν) (spec §3.0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlaneCondition {
    /// Three-dimensional (default).
    #[default]
    None,
    /// `Plane Strain: true`.
    PlaneStrain,
    /// `Plane Stress: true`.
    PlaneStress,
}

/// The elastic constants given in a material entry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ElasticConstants {
    /// `Bulk Modulus` K.
    pub bulk_modulus: Option<f64>,
    /// `Shear Modulus` G.
    pub shear_modulus: Option<f64>,
    /// `Young's Modulus` E.
    pub youngs_modulus: Option<f64>,
    /// `Poisson's Ratio` ν.
    pub poissons_ratio: Option<f64>,
}

impl ElasticConstants {
    /// K and G from exactly two given constants, with Peridigm's formulas and precedence.
    ///
    /// # Errors
    /// A message when not exactly two constants are given, or when the result is not a
    /// positive finite K and a positive finite G (e.g. ν ≥ 0.5 or ν ≤ −1).
    pub fn bulk_and_shear(&self, plane: PlaneCondition) -> Result<(f64, f64), String> {
        let given = [
            self.bulk_modulus,
            self.shear_modulus,
            self.youngs_modulus,
            self.poissons_ratio,
        ]
        .iter()
        .filter(|c| c.is_some())
        .count();
        if given != 2 {
            return Err(format!(
                "exactly two of \"Bulk Modulus\", \"Shear Modulus\", \"Young's Modulus\" and \
                 \"Poisson's Ratio\" must be given, found {given}"
            ));
        }
        let (k, g, e, nu) = (
            self.bulk_modulus,
            self.shear_modulus,
            self.youngs_modulus,
            self.poissons_ratio,
        );
        if let Some(nu) = nu
            && !(nu > -1.0 && nu < 0.5)
        {
            return Err(format!(
                "\"Poisson's Ratio\" must lie in (-1, 0.5), found {nu}"
            ));
        }
        let bulk = match (k, g, e, nu) {
            (Some(k), ..) => k,
            (None, Some(g), Some(e), _) => e * g / (3.0 * (3.0 * g - e)),
            (None, _, Some(e), Some(nu)) => match plane {
                PlaneCondition::None => e / (3.0 * (1.0 - 2.0 * nu)),
                PlaneCondition::PlaneStrain => e / (2.0 * (1.0 - nu - 2.0 * nu * nu)),
                PlaneCondition::PlaneStress => e / (2.0 * (1.0 - nu)),
            },
            (None, Some(g), None, Some(nu)) => 2.0 * g * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu)),
            _ => unreachable!("invariant: two constants are given"),
        };
        let shear = match (k, g, e, nu) {
            (_, Some(g), ..) => g,
            (Some(k), None, Some(e), _) => 3.0 * k * e / (9.0 * k - e),
            (Some(k), None, _, Some(nu)) => 3.0 * k * (1.0 - 2.0 * nu) / (2.0 * (1.0 + nu)),
            (None, None, Some(e), Some(nu)) => e / (2.0 * (1.0 + nu)),
            _ => unreachable!("invariant: two constants are given"),
        };
        if !(bulk.is_finite() && bulk > 0.0) {
            return Err(format!(
                "the elastic constants give a bulk modulus of {bulk}; it must be positive"
            ));
        }
        if !(shear.is_finite() && shear > 0.0) {
            return Err(format!(
                "the elastic constants give a shear modulus of {shear}; it must be positive"
            ));
        }
        Ok((bulk, shear))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs()
    }

    #[test]
    fn bulk_and_shear_from_youngs_and_poisson() {
        // E = 68.9e3, ν = 0.33 (utPeridigm_ElasticPlastic setup in CATALOGUE.md §2b).
        let c = ElasticConstants {
            youngs_modulus: Some(68.9e3),
            poissons_ratio: Some(0.33),
            ..Default::default()
        };
        let (k, g) = c.bulk_and_shear(PlaneCondition::None).unwrap();
        assert!(close(k, 68.9e3 / (3.0 * (1.0 - 0.66))));
        assert!(close(g, 68.9e3 / 2.66));
    }

    #[test]
    fn every_pair_round_trips() {
        let (k, g) = (130.0e9, 78.0e9);
        let e = 9.0 * k * g / (3.0 * k + g);
        let nu = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g));
        let all = [Some(k), Some(g), Some(e), Some(nu)];
        for a in 0..4 {
            for b in a + 1..4 {
                let mut v = [None; 4];
                v[a] = all[a];
                v[b] = all[b];
                let c = ElasticConstants {
                    bulk_modulus: v[0],
                    shear_modulus: v[1],
                    youngs_modulus: v[2],
                    poissons_ratio: v[3],
                };
                let (kk, gg) = c.bulk_and_shear(PlaneCondition::None).unwrap();
                assert!((kk - k).abs() < 1e-6 * k, "pair {a},{b}: K {kk}");
                assert!((gg - g).abs() < 1e-6 * g, "pair {a},{b}: G {gg}");
            }
        }
    }

    #[test]
    fn rejects_wrong_count_and_bad_poisson() {
        let one = ElasticConstants {
            bulk_modulus: Some(1.0),
            ..Default::default()
        };
        assert!(one.bulk_and_shear(PlaneCondition::None).is_err());
        let bad = ElasticConstants {
            bulk_modulus: Some(1.0),
            poissons_ratio: Some(0.5),
            ..Default::default()
        };
        assert!(
            bad.bulk_and_shear(PlaneCondition::None)
                .unwrap_err()
                .contains("Poisson")
        );
    }
}
