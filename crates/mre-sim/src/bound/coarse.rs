//! Coarse-to-fine parameterisation of the schedule: one current held over a block of `b`
//! consecutive control periods (the last block may be shorter), solved for on coarse blocks
//! first and refined (issue 22). The prolongation `u_j = v_⌊j/b⌋` is exact: a schedule that
//! is constant on each block of the coarse level is represented without change on every finer
//! level whose block divides it, so each level starts where the last one ended (same
//! objective, bit for bit). The gradient with respect to a block's current is the sum of the
//! fine gradient over the block (chain rule of the prolongation).

/// Number of blocks of `b` periods covering `k` periods.
pub fn blocks(k: usize, b: usize) -> usize {
    k.div_ceil(b.max(1))
}

/// The fine schedule `u` (length `k`) of block currents `v`: `u_j = v_⌊j/b⌋`.
pub fn prolong(v: &[f64], b: usize, u: &mut [f64]) {
    let b = b.max(1);
    for (j, x) in u.iter_mut().enumerate() {
        *x = v[j / b];
    }
}

/// The block currents of a fine schedule: each block's value where the block is constant
/// (exact, so `prolong(restrict(u)) == u` for such `u`), its mean otherwise.
pub fn restrict(u: &[f64], b: usize) -> Vec<f64> {
    u.chunks(b.max(1))
        .map(|c| {
            if c.iter().all(|&x| x == c[0]) {
                c[0]
            } else {
                c.iter().sum::<f64>() / c.len() as f64
            }
        })
        .collect()
}

/// The gradient with respect to the block currents: the fine gradient summed over each block.
pub fn restrict_gradient(g_u: &[f64], b: usize, g_v: &mut [f64]) {
    for (g, c) in g_v.iter_mut().zip(g_u.chunks(b.max(1))) {
        *g = c.iter().sum();
    }
}
