//! Energy bookkeeping of the planar plant (relative coordinates), as `crate::energy` for the
//! unidirectional one: `∫ input power = Δ stored energy + ∫ dissipated power`.

use nalgebra::Vector3;

use super::geometry::{PlanarBuilding, PADS};
use super::plant::{PlanarPlant, PlanarState};
use crate::building::BaseCondition;
use crate::real::{c, Real};

/// Relative kinetic energy `Σ ½ q̇ᵢᵀ Mᵢ q̇ᵢ` (J).
pub fn kinetic<T: Real, const N: usize>(p: &PlanarPlant<T, N>, s: &PlanarState<T, N>) -> T {
    (0..N).fold(T::zero(), |e, i| {
        e + s.v[i].dot(&(p.building.mass_matrix(i) * s.v[i])) * c(0.5)
    })
}

/// Energy (J) in the storey columns (storey 1 only on a fixed base).
pub fn storey_energy<T: Real, const N: usize>(p: &PlanarPlant<T, N>, s: &PlanarState<T, N>) -> T {
    (0..N).fold(T::zero(), |e, i| {
        if !PlanarBuilding::<T, N>::has_storey(i, p.base) {
            return e;
        }
        let d = drift(s, i, |st, j| st.q[j]);
        e + d.dot(&(p.building.storey_stiffness(i) * d)) * c(0.5)
    })
}

/// Elastic energy (J) in the pads at constant currents (A); zero on a fixed base.
pub fn pad_energy<T: Real, const N: usize>(
    p: &PlanarPlant<T, N>,
    s: &PlanarState<T, N>,
    currents: [T; PADS],
) -> T {
    if p.base == BaseCondition::Fixed {
        return T::zero();
    }
    (0..PADS).fold(T::zero(), |e, k| {
        e + p.pads[k].potential(&p.pad_deflection(s, k), currents[k])
    })
}

/// Stored energy (J): kinetic + columns + pads.
pub fn stored<T: Real, const N: usize>(
    p: &PlanarPlant<T, N>,
    s: &PlanarState<T, N>,
    currents: [T; PADS],
) -> T {
    kinetic(p, s) + storey_energy(p, s) + pad_energy(p, s, currents)
}

/// Power (W) fed in by the ground: `−Σ q̇ᵢᵀ Mᵢ r`, `r = (a_gx, a_gy, 0)`
/// ([`PlanarPlant::input_power`]).
pub fn input_power<T: Real, const N: usize>(
    p: &PlanarPlant<T, N>,
    s: &PlanarState<T, N>,
    ag: [T; 2],
) -> T {
    p.input_power(s, ag)
}

/// Power (W) dissipated by the column dampers and, on the isolator, by the pads
/// ([`PlanarPlant::dissipation`]).
pub fn dissipation<T: Real, const N: usize>(
    p: &PlanarPlant<T, N>,
    s: &PlanarState<T, N>,
    currents: [T; PADS],
) -> T {
    p.dissipation(s, currents)
}

fn drift<T: Real, const N: usize>(
    s: &PlanarState<T, N>,
    i: usize,
    f: impl Fn(&PlanarState<T, N>, usize) -> Vector3<T>,
) -> Vector3<T> {
    if i == 0 {
        f(s, 0)
    } else {
        f(s, i) - f(s, i - 1)
    }
}
