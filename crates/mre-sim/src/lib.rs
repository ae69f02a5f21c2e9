//! # mre-sim: records, closed-loop runs, comparisons and reports
//!
//! The host side of the toolkit (`std`). "DESIGN §n", here and throughout the crate, means
//! section n of the project's design document, `docs/design.md` in the repository.
//!
//! Table of contents:
//! - [`error`]: the library's [`Error`] (path, line, key and cause kept) and [`error::report`];
//! - [`record`]: ground-motion records (PEER AT2, CSV with units), resolved by name or path;
//! - [`catalogue`]: the bundled records, their provenance and the tuning / held-out split;
//! - [`config`]: the TOML run configuration (pure data; `[sim]`, `[robust]` and the
//!   imperfections' sections in submodules), depending only on [`error`];
//! - [`limits`]: bounds on every input-derived size (samples, steps), checked before allocating;
//! - [`plausibility`]: refusals of impossible and warnings on implausible settings, and the
//!   RK4 stability check of the plant step against the highest natural frequency;
//! - [`intensity`]: PGA, PGV, Arias intensity, scaling to a PGA, response spectra;
//! - [`sim`]: the closed loop (RK4 plant, sampled controller, held command);
//! - [`record_pair`], [`planar_sim`], [`planar_controllers`], [`planar_report`], [`planar_job`]: the cabinet in plan on two pads
//!   under both ground components (DESIGN §14): record pairs, the loop, its pad laws, its summary;
//!   [`planar_compare`], [`planar_suite`]: `compare --planar` and `suite --planar`;
//! - [`simulation`]: the typed entry point: [`Simulation`], its builder, [`Controller`] with
//!   typed settings, [`RunResult`];
//! - [`scenario`]: a configuration with its record, run by controller name, 1–6 floors;
//! - [`report`]: `summary.json`, `timeseries.csv` and the printed table;
//! - [`timeseries`]: the layout of `timeseries.csv` and its one reader (Rust and Python);
//! - [`compare`]: every controller against the fixed base, the peak-response table;
//! - [`indices`]: the evaluation indices J1–J12 of a run, shared by suite, robust and tune;
//! - [`suite`]: every controller × record × intensity, `suite.csv`;
//! - [`imperfect`]: plant ≠ model, sensors, coil lag and slew, faults (all off by default);
//! - [`robust`]: the Monte Carlo over mismatch, noise and delay, `robust.csv`, `summary.md`;
//! - [`bound`]: the physical limit, the clairvoyant current schedule (forward, adjoint, PANOC);
//!   [`schedule_replay`]: a bound's `schedule.csv` read back and replayed;
//! - [`tune`]: a grid over a controller's settings on the tuning records, the choice as TOML;
//! - [`spectrum`]: amplitude spectra and acceleration transmissibility (FFT);
//! - [`floor_spectrum`]: floor response spectra (what equipment on a floor feels);
//! - [`html`] (feature `plots`): the self-contained `report.html` of every job;
//! - [`export`]: the MPC QPs of a closed-loop run as JSON lines (for peer solvers);
//! - [`plots`], [`heatmap`], [`compare_plots`], [`suite_plots`], [`robust_plots`],
//!   [`bound_figure`], [`planar_figure`], [`peak_figure`] (feature `plots`): SVG
//!   figures (plotters);
//! - `cli` (feature `cli`): the `mre-sim` command line; not public API.
//!
//! Controllers are built by name by [`mre_control::registry`]; the bench-test campaign,
//! identification and training live in `mre-fit`.
//!
//! Features: `plots` (plotters) and `cli` (clap, indicatif, anyhow, and `mre-fit` for the
//! offline subcommands; implies `plots`), both on by default. A library user such as the
//! Python module turns both off.
//!
//! A run, from the crate root: a [`Simulation`] built over a [`Config`] (every part defaults
//! to the reference cabinet on El Centro) with a typed [`Controller`], checked once by
//! [`SimulationBuilder::build`], run into one [`RunResult`]: the [`Summary`] (the contents of
//! `summary.json`, its [`Counters`] under the same names) and the [`RunOutput`] (time series).
//!
//! ```
//! use mre_sim::{Controller, MpcNnSettings, Simulation};
//!
//! let mut settings = MpcNnSettings::default();
//! settings.mpc.horizon = 10; // control periods
//! let run = Simulation::builder()
//!     .record("elcentro")
//!     .pga(0.3) // g
//!     .duration(2.0) // s
//!     .floors(3)
//!     .controller(Controller::MpcNn(settings))
//!     .build()?
//!     .run()?;
//! assert_eq!(run.summary.counters, run.output.counters);
//! assert_eq!(run.output.counters.control_steps, 401); // 2 s at ts = 5 ms, both ends
//! assert!(run.summary.peak_abs_accel_mps2.iter().all(|a| *a > 0.0)); // m/s²
//! # Ok::<(), mre_sim::Error>(())
//! ```
//!
//! The command line's way, a controller by name with its settings in the configuration's
//! `[controllers.…]` tables (dotted keys such as `controllers.mpc.horizon`), reads the same
//! types: [`Controller::configured`]; [`Scenario::run`] runs a controller by name.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub(crate) mod applies;
pub(crate) mod atomic;
pub mod bound;
#[cfg(feature = "plots")]
pub mod bound_figure;
pub mod catalogue;
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod cli;
pub(crate) mod closed_loop;
pub mod compare;
#[cfg(feature = "plots")]
pub mod compare_plots;
pub mod config;
pub mod error;
pub mod export;
pub(crate) mod flags;
pub mod floor_spectrum;
#[cfg(feature = "plots")]
pub mod heatmap;
pub(crate) mod held_out;
#[cfg(feature = "plots")]
pub mod html;
pub mod imperfect;
pub mod indices;
pub mod intensity;
pub mod limits;
pub(crate) mod magnitudes;
#[cfg(feature = "plots")]
pub mod peak_figure;
pub mod planar_compare;
pub mod planar_controllers;
#[cfg(feature = "plots")]
pub mod planar_figure;
pub mod planar_job;
pub mod planar_refusals;
pub mod planar_report;
pub mod planar_sim;
pub mod planar_suite;
pub mod plausibility;
#[cfg(feature = "plots")]
pub mod plots;
pub mod preview_oracle;
pub mod provenance;
pub mod record;
pub mod record_pair;
pub mod report;
pub mod robust;
#[cfg(feature = "plots")]
pub mod robust_plots;
pub mod scenario;
pub mod schedule_replay;
pub mod sim;
pub mod simulation;
pub mod spectrum;
pub mod suite;
pub mod suite_bound;
#[cfg(feature = "plots")]
pub mod suite_plots;
pub mod timeseries;
pub mod tune;

pub use config::Config;
pub use error::{Error, Result};
pub use report::Summary;
pub use scenario::Scenario;
pub use sim::{Counters, RunOutput};
pub use simulation::{
    ClippedOptimalSettings, Controller, ControllersConfig, InverseConfig, LqrSettings,
    LyapunovSettings, MpcAnalyticSettings, MpcNnSettings, MpcSettings, NmpcSettings, NnConfig,
    OnOffSettings, PassiveSettings, RunResult, Simulation, SimulationBuilder, SlidingModeSettings,
};
