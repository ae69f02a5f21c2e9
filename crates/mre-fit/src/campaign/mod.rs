//! The synthetic bench-test campaign (DESIGN §5.2, §5.4): force–displacement tests of the
//! MRE mounts synthesised from the isolator model, for identification and for training the
//! neural-network inverse model.
//!
//! The bench drives the mounts alone (no ball transfer units), so the measured force is
//! `F_MRE(x, v, I)` of [`IsolatorParams::force`] plus Gaussian noise. Two presets
//! ([`CampaignSettings::preset`]):
//!
//! - `article` ([`CampaignSettings::article`], the [`Default`]; DESIGN §5.2): 94 tests,
//!   66,060 training + 7,540 validation = 73,600 rows, no test set. Every test has a
//!   deflection of one sine (harmonic) or a sum of sines (multi-sine), peak 0.5–5 mm,
//!   frequencies 0.5–10 Hz (log-uniform), and a current constant (a grid over 0–6 A) or
//!   slowly varying (a raised cosine between two levels in 0–6 A at 0.1–0.5 Hz).
//! - `wide` ([`CampaignSettings::wide`], `mre-sim campaign`'s default; issue 12): the strokes,
//!   velocities and currents the closed loop visits (El Centro ×1.0: up to 11.3 mm and
//!   0.29 m/s, 0–6 A). 120 tests of 3 s, 96 training + 12 validation (early stopping) + 12
//!   test = 57,600 + 7,200 + 7,200 = 72,000 rows. Peaks 0.5–15 mm (**beyond the 5 mm
//!   identification envelope: the model is extrapolated there**, and `campaign.json` says
//!   so), 0.3–10 Hz, peak velocity at most 0.35 m/s; besides the article's types,
//!   broadband deflections (24 sines, random phases, 1/f amplitudes) and stepped (random
//!   levels held 0.1–1 s) or swept (0–6 A triangle) currents; see [`TestMix::Wide`].
//!
//! Force noise: Gaussian, standard deviation `noise × max|F|` with `max|F|` the peak of the
//! test's noise-free force (so `noise = 0.015` is 1.5 % of the test's force amplitude).
//!
//! Validity rule (DESIGN §2): above about 3.5 A the cubic term is softening and a large stroke
//! would reach negative tangent stiffness. A test with a constant or slow current has its peak
//! deflection capped so that its highest current stays within the safety clamp
//! [`Isolator::safe_current`] at that deflection (tangent stiffness ≥ 0.5·k(0)); with the
//! article's parameters that is about 2.6 mm at 6 A and no cap below about 3.6 A. A stepped or
//! swept current is applied as `min(I, I_safe(x(t)))` sample by sample, as the loop does, so
//! the data show what the loop can ask for at large strokes.
//!
//! Test 0 is always the article's Figure 8 case: harmonic, 4 Hz, 2 mm, 0 A.
//!
//! The inverse-model data set (`inverse.csv`) is made of the same tests, one row per sample
//! after the first (so that `x(t − Ts)` exists), exactly `train_rows + validation_rows +
//! test_rows` rows, the last column `test_id` naming each row's test. Validation and test
//! sets are drawn from the same distribution: whole tests, spread evenly over the test list
//! (whose types and currents cycle) by [`held_out_roles`], are held out and placed after the
//! training rows (validation, then test). Each role's tests share its rows evenly.
//!
//! Table of contents:
//! - [`settings`]: [`CampaignSettings`], the presets and their checks;
//! - [`spec`]: test specifications, the synthesised tests and rows, [`Campaign`];
//! - [`generate`](mod@generate): the generator, [`generate()`];
//! - [`io`]: the files (writers, readers, `params.json`) and [`DataError`].

pub mod generate;
pub mod io;
pub mod settings;
pub mod spec;

pub use generate::*;
pub use io::params::*;
pub use io::read::*;
pub use io::write::*;
pub use io::*;
pub use settings::*;
pub use spec::*;
