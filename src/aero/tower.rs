//! A rotor's tower as the aerodynamics sees it: a straight cylinder from its base to its top
//! whose diameter varies along its height, and the potential flow around it.
//!
//! The influence on the wind is AeroDyn's `TwrPotent = 1` (J. Jonkman et al., *AeroDyn v15
//! User's Guide and Theory Manual*, NREL, "Tower Influence"; the same model as C. Bak,
//! H. Aagaard Madsen, U. S. Paulsen, *Influence from blade-tower interaction on fatigue loads
//! and dynamics*, Risø, 2001, without their drag term): the undisturbed wind's component
//! normal to the tower axis, of speed W, flows around a cylinder of the local radius a as the
//! doublet flow of the complex potential w(ζ) = W (ζ + a²/ζ). In the tower's plane at the
//! point's height, x along that component and y = axis × x, with x̄ = x/a and ȳ = y/a,
//! the velocity added to the wind is
//!
//!   Δu = −W (x̄² − ȳ²)/(x̄² + ȳ²)²,   Δv = −2 W x̄ ȳ/(x̄² + ȳ²)²,
//!
//! upstream and downstream alike (the viscous wake downstream of the tower, AeroDyn's
//! `TwrShadow`, is not modelled: it matters for downwind rotors). Above the top or below the
//! base the tower has no influence. The equations are built in `formulate::aero`.

/// What is wrong with a tower's geometry.
#[derive(Clone, Debug, PartialEq)]
pub enum TowerError {
    /// Base and top are the same point.
    ZeroLength,
    /// `diameters` and `heights` differ in length, or `heights` is missing for several
    /// diameters (their counts).
    Lengths { diameters: usize, heights: usize },
    /// `heights[index]` is not above the height before it.
    NotIncreasing { index: usize },
    /// `heights[index]` lies outside 0 … the tower's length \[m\].
    OutsideTower { index: usize, height: f64, length: f64 },
    /// `diameters[index]` is not positive and finite.
    Diameter { index: usize, value: f64 },
}

/// The tower: a straight axis and its diameter against the height along it.
#[derive(Clone, Debug, PartialEq)]
pub struct Tower {
    /// Base point \[m, world\]; shape (3).
    pub base: [f64; 3],
    /// Top point \[m, world\]; shape (3).
    pub top: [f64; 3],
    /// Distances from the base along the axis at which the diameter is given \[m\]; shape (n),
    /// increasing, within 0 … |top − base|.
    pub heights: Vec<f64>,
    /// Diameter at each height \[m\]; shape (n), positive; linear between the heights and held
    /// beyond the first and last.
    pub diameters: Vec<f64>,
}

impl Tower {
    /// A tower checked: a diameter alone holds along the whole tower; several need as many
    /// heights, increasing and on the tower.
    pub fn new(base: [f64; 3], top: [f64; 3], heights: Option<Vec<f64>>, diameters: Vec<f64>) -> Result<Tower, TowerError> {
        let length = Tower::axis_length(base, top);
        if length.is_nan() || length <= 0.0 {
            return Err(TowerError::ZeroLength);
        }
        if let Some((index, &value)) = diameters.iter().enumerate().find(|(_, d)| !(d.is_finite() && **d > 0.0)) {
            return Err(TowerError::Diameter { index, value });
        }
        let heights = match heights {
            Some(h) => h,
            None if diameters.len() == 1 => vec![0.0],
            None => return Err(TowerError::Lengths { diameters: diameters.len(), heights: 0 }),
        };
        if heights.len() != diameters.len() || heights.is_empty() {
            return Err(TowerError::Lengths { diameters: diameters.len(), heights: heights.len() });
        }
        if let Some(index) = (1..heights.len()).find(|&i| heights[i] <= heights[i - 1]) {
            return Err(TowerError::NotIncreasing { index });
        }
        let slack = 1e-9 * length;
        if let Some((index, &height)) = heights.iter().enumerate().find(|(_, h)| !(**h >= -slack && **h <= length + slack)) {
            return Err(TowerError::OutsideTower { index, height, length });
        }
        Ok(Tower { base, top, heights, diameters })
    }

    /// Distance from `base` to `top` \[m\].
    pub fn axis_length(base: [f64; 3], top: [f64; 3]) -> f64 {
        let d = [top[0] - base[0], top[1] - base[1], top[2] - base[2]];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }

    /// Length of the axis from base to top \[m\].
    pub fn length(&self) -> f64 {
        Tower::axis_length(self.base, self.top)
    }

    /// Unit vector of the axis, base to top \[-\]; shape (3).
    pub fn axis(&self) -> [f64; 3] {
        let l = self.length();
        [(self.top[0] - self.base[0]) / l, (self.top[1] - self.base[1]) / l, (self.top[2] - self.base[2]) / l]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_is_checked() {
        let (b, t) = ([0.0, 0.0, 0.0], [0.0, 0.0, 80.0]);
        assert!(Tower::new(b, t, None, vec![4.0]).is_ok());
        assert_eq!(Tower::new(b, b, None, vec![4.0]).unwrap_err(), TowerError::ZeroLength);
        assert_eq!(Tower::new(b, t, None, vec![4.0, 3.0]).unwrap_err(), TowerError::Lengths { diameters: 2, heights: 0 });
        assert_eq!(Tower::new(b, t, Some(vec![0.0, 0.0]), vec![4.0, 3.0]).unwrap_err(), TowerError::NotIncreasing { index: 1 });
        assert!(matches!(Tower::new(b, t, Some(vec![0.0, 90.0]), vec![4.0, 3.0]).unwrap_err(), TowerError::OutsideTower { index: 1, .. }));
        assert!(matches!(Tower::new(b, t, None, vec![-1.0]).unwrap_err(), TowerError::Diameter { index: 0, .. }));
        let tw = Tower::new(b, t, Some(vec![0.0, 80.0]), vec![6.0, 4.0]).unwrap();
        assert_eq!(tw.axis(), [0.0, 0.0, 1.0]);
        assert_eq!(tw.length(), 80.0);
    }
}
