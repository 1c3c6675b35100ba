//! The altitude layers of the 3D lattice: z_k = z_0 + k x step (m AMSL), from the lowest ground
//! plus the clearance up to the ceiling, counted and checked before anything is allocated.

use super::params::Params3d;
use crate::error::{Error, Result, num};
use crate::scenario::default_ceiling_m;
use crate::terrain::Terrain;

/// Most altitude layers (a layer index is kept in a byte, 255 meaning none).
pub const MAX_LAYERS: usize = 254;

/// Slack when an altitude given by the user is compared with a layer's, m.
const ON_LAYER_M: f64 = 1e-6;

/// An altitude for a message: to the centimetre, as [`num`] writes numbers.
fn metres(v: f64) -> String {
    num((v * 100.0).round() / 100.0)
}

/// The layers: `count` altitudes `z0 + k step`, k = 0..count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layers {
    pub z0: f64,
    pub step: f64,
    pub count: usize,
}

impl Layers {
    /// The layers of `terrain` under `params`: z_0 is the lowest ground plus `min_clearance_m`
    /// (no route can fly lower anywhere), and the top layer the highest at or below the ceiling.
    /// Without `ceiling_m`, the ceiling is the lowest layer at or above the highest ground plus
    /// the clearance (`scenario::default_ceiling_m`, which `UavSpec::ceiling_m` reads too): the
    /// lowest altitude clear of all terrain, so that flat ground has one layer. Refused, naming the field, when the ceiling is below z_0 or the layers would be
    /// more than `MAX_LAYERS`.
    pub fn of(source: &str, terrain: &Terrain, params: &Params3d) -> Result<Layers> {
        let low = terrain
            .heights()
            .iter()
            .fold(f64::INFINITY, |m, &h| m.min(f64::from(h)));
        let z0 = low + params.min_clearance_m;
        let step = params.altitude_step_m;
        if let Some(c) = params.ceiling_m
            && c < z0 - ON_LAYER_M
        {
            return Err(Error::scenario(
                source,
                "uav.ceiling_m",
                format!(
                    "{} m is below the lowest altitude the clearance allows anywhere, {} m (the \
                     lowest ground, {} m, plus min_clearance_m)",
                    metres(c),
                    metres(z0),
                    metres(low)
                ),
            ));
        }
        // the scenario's one definition of the default ceiling
        let ceiling = params.ceiling_m.unwrap_or_else(|| {
            default_ceiling_m(low, terrain.max_height(), params.min_clearance_m, step)
        });
        let top = ((ceiling - z0) / step + ON_LAYER_M / step).floor().max(0.0);
        if top + 1.0 > MAX_LAYERS as f64 {
            return Err(Error::limit(
                source,
                "uav.altitude_step_m",
                format!(
                    "{} m layers from {} m to the ceiling, {} m, are {} layers (limit \
                     {MAX_LAYERS}); use a larger altitude_step_m or a lower ceiling_m",
                    metres(step),
                    metres(z0),
                    metres(z0 + top * step),
                    top + 1.0
                ),
            ));
        }
        Ok(Layers {
            z0,
            step,
            count: top as usize + 1,
        })
    }

    /// The altitude of layer `k`, m AMSL.
    #[inline]
    pub fn z(&self, k: usize) -> f64 {
        self.z0 + k as f64 * self.step
    }

    /// The highest layer's altitude.
    pub fn top(&self) -> f64 {
        self.z(self.count - 1)
    }

    /// The lowest layer at least `clearance_m` above `ground_m`, if any.
    pub fn lowest_above(&self, ground_m: f64, clearance_m: f64) -> Option<usize> {
        let k = ((ground_m + clearance_m - self.z0) / self.step - 1e-9)
            .ceil()
            .max(0.0);
        let k = k as usize;
        // the rounding above may land one layer low
        let k = if self.z(k) < ground_m + clearance_m {
            k + 1
        } else {
            k
        };
        (k < self.count).then_some(k)
    }

    /// The layer of an altitude the user gave (`field` names it): it must lie on a layer at
    /// least `clearance_m` above `ground_m`.
    pub fn layer_of(
        &self,
        source: &str,
        field: &str,
        alt_m: f64,
        ground_m: f64,
        clearance_m: f64,
    ) -> Result<usize> {
        let k = ((alt_m - self.z0) / self.step).round();
        let on = k >= 0.0
            && (k as usize) < self.count
            && (self.z(k as usize) - alt_m).abs() <= ON_LAYER_M;
        if !on || alt_m < ground_m + clearance_m - ON_LAYER_M {
            let lowest = self.lowest_above(ground_m, clearance_m).map(|k| self.z(k));
            return Err(Error::scenario(
                source,
                field,
                format!(
                    "{} m is not an allowed layer there: the layers are {} m + k x {} m up to {} \
                     m, and the ground there is {} m, so the lowest allowed is {}",
                    metres(alt_m),
                    metres(self.z0),
                    metres(self.step),
                    metres(self.top()),
                    metres(ground_m),
                    lowest.map_or("none".to_string(), |z| format!("{} m", metres(z)))
                ),
            ));
        }
        Ok(k as usize)
    }
}
