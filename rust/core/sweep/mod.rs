//! Monte-Carlo and design sweeps: many independent runs, in parallel,
//! reduced to figures as they stream, reproducible whatever the thread
//! count or chunking.
//!
//! Reading order, from the front door down:
//!
//! 1. [`study`]: the front door. One spec (models, speeds, road, channels,
//!    road holding, enveloping, path) in, every run's figures out.
//! 2. [`figures`]: the figure table, the one list of what a run reports
//!    (name, unit, per channel or wheel, rule over speeds, spectral or not).
//! 3. [`engine`]: the batch engine: tasks (model, speed, realisation) on all
//!    cores, chunk by chunk, results in task order.
//! 4. [`monte_carlo`]: one (model, speed): [`monte_carlo::PointRunner`] picks
//!    the path of each run and reduces it to [`monte_carlo::RunFigures`]
//!    (the general loop and its scalar reducer, the exact paths of a linear
//!    model, the hand-over to the lane kernel).
//! 5. [`exact`]: the closed-form evaluation of a linear model's RK4 map on a
//!    sum of sines.
//! 6. [`lane`]: the lane kernel, several realisations stepped at once: its
//!    lane arithmetic, the fused RK4 step, the lane-wise reducers and the
//!    stage road with its interpolation filters.
//!
//! Every path gives the general loop's RK4 result up to round-off, and a
//! run's figures never depend on the path's neighbours (lane group, chunk,
//! thread).

pub mod engine;
pub mod exact;
pub mod figures;
pub mod lane;
pub mod monte_carlo;
pub mod study;

pub use engine::{run_task_groups, run_tasks, task_grid, BatchControl, Task};
