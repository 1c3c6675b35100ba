//! Changes to a validated scenario (a radar or a no-fly zone added or removed), each validated as
//! the loader validates a scenario, so that a changed scenario is one the loader would accept;
//! `World`'s updates build on them.

use super::{Heights, NoFlyZone, RadarSpec, Scenario};
use crate::error::{Error, Result};

impl Scenario {
    /// Adds a radar as the last; refused with the loader's message (naming `radar[i]`) when the
    /// scenario would break a rule, and then unchanged.
    pub fn add_radar(&mut self, radar: RadarSpec) -> Result<()> {
        self.change(|s| {
            s.radars.push(radar);
            Ok(())
        })
    }

    /// Removes the radar `index` (the others keep their order) and gives it back.
    pub fn remove_radar(&mut self, index: usize) -> Result<RadarSpec> {
        self.change(|s| {
            s.present("radar", "radar", index, s.radars.len())?;
            Ok(s.radars.remove(index))
        })
    }

    /// Adds a no-fly zone as the last; refused with the loader's message (naming
    /// `no_fly[i].polygon`, or the start or target it would cover), and then unchanged.
    pub fn add_no_fly(&mut self, zone: NoFlyZone) -> Result<()> {
        self.change(|s| {
            s.no_fly.push(zone);
            Ok(())
        })
    }

    /// Removes the no-fly zone `index` (the others keep their order) and gives it back.
    pub fn remove_no_fly(&mut self, index: usize) -> Result<NoFlyZone> {
        self.change(|s| {
            s.present("no_fly", "no-fly zone", index, s.no_fly.len())?;
            Ok(s.no_fly.remove(index))
        })
    }

    /// Attaches the heights read from `terrain.dem` (at the map's grid points, row 0 south);
    /// refused when the scenario has no `terrain.dem` or the heights do not fit the map or lie
    /// outside [`HEIGHT_RANGE_M`](super::HEIGHT_RANGE_M), and then unchanged.
    pub fn set_terrain_heights(&mut self, heights: Heights) -> Result<()> {
        self.change(|s| match &mut s.terrain {
            Some(t) if t.dem.is_some() => {
                t.heights_m = Some(heights);
                Ok(())
            }
            _ => Err(Error::scenario(
                &s.name,
                "terrain.dem",
                "heights are attached to a scenario whose [terrain] has dem; this one has none",
            )),
        })
    }

    /// Applies `edit` to a copy, validates the copy and takes it; on any error nothing changes.
    fn change<T>(&mut self, edit: impl FnOnce(&mut Scenario) -> Result<T>) -> Result<T> {
        let mut next = self.clone();
        let out = edit(&mut next)?;
        next.validate(&next.name)?;
        *self = next;
        Ok(out)
    }

    /// Refuses an index past the `count` items of the list `field`.
    fn present(&self, field: &str, what: &str, index: usize, count: usize) -> Result<()> {
        if index < count {
            return Ok(());
        }
        Err(self.no_such(field, what, &index.to_string(), count))
    }

    /// The error for `index` (as given: negative, too large, or not a whole number) into the
    /// list `field` of `count` items (`what` they are), naming `field[index]` and the indices
    /// the list has.
    pub fn no_such(&self, field: &str, what: &str, index: &str, count: usize) -> Error {
        let digits = index.strip_prefix('-').unwrap_or(index);
        let whole = !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit());
        let has = match count {
            0 => "the scenario has none".to_string(),
            n => format!("the scenario has {n}, numbered 0 to {}", n - 1),
        };
        let message = if whole {
            format!("there is no {what} {index}: {has}")
        } else {
            format!("there is no {what} {index}: an index is a whole number; {has}")
        };
        Error::scenario(&self.name, format!("{field}[{index}]"), message)
    }
}
