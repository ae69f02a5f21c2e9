//! The fixed-size MPC in `f32` (as on a microcontroller) follows the `f64` one.

mod mpc_support;

use mpc_support::*;
use mre_control::mpc::{BandMode, FixedMpc, MpcSettings};
use mre_control::{Measurement, PrimaryLaw};
use mre_model::{Btu, Isolator, ShearBuilding, State};

#[test]
fn f32_mpc_tracks_f64_mpc_in_closed_loop() {
    let rec = elcentro();
    let settings = MpcSettings {
        band: BandMode::First,
        ..Default::default()
    };
    let mut m64 = FixedMpc::<f64, 3, 6, 20>::fixed(
        &settings,
        &ShearBuilding::cabinet(),
        Isolator::default(),
        btu(),
    )
    .unwrap();
    let mut m32 = FixedMpc::<f32, 3, 6, 20>::fixed(
        &settings,
        &ShearBuilding::cabinet(),
        Isolator::default(),
        Btu::for_mass(90.0).unwrap(),
    )
    .unwrap();
    let (mut worst, mut n) = (0.0f64, 0);
    run_ideal(&mut m64, &rec, 3.0, |_, st| {
        let mut s = State::<f32, 3>::rest();
        for i in 0..3 {
            s.x[i] = st.m.state.x[i] as f32;
            s.v[i] = st.m.state.v[i] as f32;
        }
        let m = Measurement {
            t: st.m.t as f32,
            state: s,
            ag: st.m.ag as f32,
        };
        let (u, d) = m32.desired_force(&m);
        // Both laws see the same applied force.
        m32.observe_applied(st.u as f32);
        // Compare inside the isolator's envelope (beyond it the pinned band edges are the
        // cubic model's steep passive force, where f32 and f64 round the pin differently).
        if d.status.is_ok() && st.diag.status.is_ok() && st.m.state.x[0].abs() <= 5e-3 {
            worst = worst.max((u as f64 - st.u).abs());
            n += 1;
        }
    });
    println!("f32 vs f64 over {n} steps: worst first-move gap {worst:.3e} N");
    assert!(n > 300, "{n}");
    assert!(worst < 1e-4 * settings.u_max, "{worst}");
}
