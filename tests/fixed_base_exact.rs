//! An independent anchor for the simulator: the fixed-base cabinet is linear, so its response
//! to the piecewise-linear ground acceleration is computed exactly, by a first-order-hold
//! discretisation through one augmented matrix exponential (nalgebra's `exp`, not the
//! project's), and the simulator's RK4 peaks must match it to 1e-5 relative over the whole
//! El Centro record.

use mre_model::BaseCondition;
use mre_sim::config::Config;
use mre_sim::scenario::Scenario;
use nalgebra::DMatrix;

#[test]
fn fixed_base_peaks_match_the_exact_first_order_hold_solution() {
    let cfg = Config::default();
    let sc = Scenario::new(cfg.clone()).unwrap();
    let (summary, out) = sc.run("fixed-base").unwrap();
    let b = cfg.building::<3>().unwrap();
    let n = 3;
    let m = b.mass_matrix();
    let k = b.stiffness_matrix(BaseCondition::Fixed);
    let c = b.damping_matrix(BaseCondition::Fixed);
    let minv = m.try_inverse().unwrap();
    let (mk, mc) = (-(minv * k), -(minv * c));
    // w = [x (3), v (3), a_g, da_g/dt]: ż = A z + E a_g, a_g linear over each step.
    let s = 2 * n + 2;
    let h = cfg.sim.dt;
    let mut f = DMatrix::<f64>::zeros(s, s);
    for i in 0..n {
        f[(i, n + i)] = 1.0;
        for j in 0..n {
            f[(n + i, j)] = mk[(i, j)];
            f[(n + i, n + j)] = mc[(i, j)];
        }
        f[(n + i, 2 * n)] = -1.0;
    }
    f[(2 * n, 2 * n + 1)] = 1.0;
    let phi = (f * h).exp();
    let g = sc.record();
    let steps = out.trace.len();
    let mut z = vec![0.0; 2 * n];
    let (mut peak_a, mut peak_x) = (vec![0.0_f64; n], vec![0.0_f64; n]);
    for step in 0..steps {
        let t = step as f64 * h;
        for i in 0..n {
            let a: f64 = (0..n)
                .map(|j| mk[(i, j)] * z[j] + mc[(i, j)] * z[n + j])
                .sum();
            peak_a[i] = peak_a[i].max(a.abs());
            peak_x[i] = peak_x[i].max(z[i].abs());
        }
        let (a0, a1) = (g.accel_at(t), g.accel_at(t + h));
        let w: Vec<f64> = z.iter().copied().chain([a0, (a1 - a0) / h]).collect();
        z = (0..2 * n)
            .map(|r| (0..s).map(|q| phi[(r, q)] * w[q]).sum())
            .collect();
    }
    let worst = (0..n)
        .map(|i| {
            let ea = ((summary.peak_abs_accel_mps2[i] - peak_a[i]) / peak_a[i]).abs();
            let ex = ((summary.peak_rel_disp_m[i] - peak_x[i]) / peak_x[i]).abs();
            ea.max(ex)
        })
        .fold(0.0_f64, f64::max);
    eprintln!("largest relative peak difference, RK4 vs exact FOH: {worst:.2e}");
    for i in 0..n {
        let (sa, sx) = (summary.peak_abs_accel_mps2[i], summary.peak_rel_disp_m[i]);
        assert!(
            ((sa - peak_a[i]) / peak_a[i]).abs() < 1e-5,
            "floor {}: peak |a| {sa} vs exact {}",
            i + 1,
            peak_a[i]
        );
        assert!(
            ((sx - peak_x[i]) / peak_x[i]).abs() < 1e-5,
            "floor {}: peak |x| {sx} vs exact {}",
            i + 1,
            peak_x[i]
        );
    }
    // The anchor is not trivial: El Centro moves the cabinet by millimetres.
    assert!(peak_x[2] > 5e-3, "{peak_x:?}");
}
