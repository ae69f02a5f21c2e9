//! A failed solve leaves the fixed-size solver's warm start at the last good active set.

mod mpc_support;

use mre_control::mpc::{FixedOptions, FixedQp, QpSolution, WarmStart};
use mre_control::SolveStatus;

#[test]
fn a_failed_solve_keeps_the_last_good_active_set() {
    let opts = FixedOptions {
        max_iter: 0,
        tol: 1e-9,
    };
    let mut checked = 0;
    for seed in 0..40 {
        let qp = mpc_support::random_qp::<10>(&mut mpc_support::rng(seed));
        let mut solver = FixedQp::new(&qp.h, opts).unwrap();
        let mut sol = QpSolution::default();
        solver.solve(&qp, WarmStart::Cold, &mut sol);
        assert_eq!(sol.status, SolveStatus::Solved);
        let q = solver.warm_start_size();
        if q < 2 {
            continue; // want a few active constraints
        }
        let cold_iters = sol.iterations;
        // A failing solve: a NaN in the linear term.
        let mut bad = qp.clone();
        bad.g[3] = f64::NAN;
        solver.solve(&bad, WarmStart::Same, &mut sol);
        assert_eq!(sol.status, SolveStatus::NumericalError);
        assert_eq!(
            solver.warm_start_size(),
            q,
            "seed {seed}: the failure dropped the warm start"
        );
        // And one that stops at the iteration cap (1 change allowed, the QP needs more cold).
        if cold_iters > 1 {
            let mut capped = FixedQp::new(
                &qp.h,
                FixedOptions {
                    max_iter: 1,
                    tol: 1e-9,
                },
            )
            .unwrap();
            capped.solve(&qp, WarmStart::Cold, &mut sol);
            assert_eq!(sol.status, SolveStatus::MaxIterations);
            assert_eq!(capped.warm_start_size(), 0);
        }
        // The same QP again, warm from the kept set: already optimal, no change needed.
        solver.solve(&qp, WarmStart::Same, &mut sol);
        assert_eq!(sol.status, SolveStatus::Solved);
        assert_eq!(
            sol.iterations, 0,
            "seed {seed}: warm start not used ({cold_iters} cold)"
        );
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} QPs with active constraints");
}
