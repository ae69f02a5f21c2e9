//! Energy bookkeeping for the plants, to check an integration against the balance
//! `∫ input power = stored energy + ∫ dissipated power` (relative coordinates).

use crate::building::BaseCondition;
use crate::plant::{IsolatedPlant, Plant, State};
use crate::real::{c, Real};

/// Kinetic plus storey-spring energy (J) of the structure, relative to the ground.
pub fn structure_energy<T: Real, const N: usize, P: Plant<T, N>>(plant: &P, s: &State<T, N>) -> T {
    let b = plant.building();
    let half = c::<T>(0.5);
    let mut e = T::zero();
    for i in 0..N {
        e += half * b.masses()[i] * s.v[i] * s.v[i];
        let below = if i == 0 { T::zero() } else { s.x[i - 1] };
        if i > 0 || plant.base() == BaseCondition::Fixed {
            let d = s.x[i] - below;
            e += half * b.stiffnesses()[i] * d * d;
        }
    }
    e
}

/// Power (W) fed in by the ground: `−Σ m_i a_g ẋ_ri`.
pub fn input_power<T: Real, const N: usize, P: Plant<T, N>>(
    plant: &P,
    s: &State<T, N>,
    ag: T,
) -> T {
    let m = plant.building().masses();
    m.iter()
        .zip(s.v.iter())
        .fold(T::zero(), |p, (&mi, &vi)| p - mi * ag * vi)
}

/// Power (W) dissipated by the storey dampers.
pub fn storey_dissipation<T: Real, const N: usize, P: Plant<T, N>>(
    plant: &P,
    s: &State<T, N>,
) -> T {
    let b = plant.building();
    let mut p = T::zero();
    for i in 0..N {
        if i == 0 && plant.base() == BaseCondition::Isolated {
            continue;
        }
        let below = if i == 0 { T::zero() } else { s.v[i - 1] };
        let dv = s.v[i] - below;
        p += b.dampings()[i] * dv * dv;
    }
    p
}

/// Power (W) dissipated in the isolator at a constant current (A): viscous `c(I)·v²` plus the
/// rolling resistance `F_BTU·v`.
pub fn isolator_dissipation<T: Real, const N: usize>(
    plant: &IsolatedPlant<T, N>,
    s: &State<T, N>,
    current: T,
) -> T {
    let v = s.v[0];
    plant.isolator.params().damping(current) * v * v + plant.btu.force(v) * v
}

/// Elastic energy (J) stored in the MRE mounts at a constant current (A).
pub fn isolator_energy<T: Real, const N: usize>(
    plant: &IsolatedPlant<T, N>,
    s: &State<T, N>,
    current: T,
) -> T {
    plant.isolator.params().potential(s.x[0], current)
}
