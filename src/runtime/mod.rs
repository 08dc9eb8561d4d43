//! What runs beside the requests, in `serve` and `tolplan worker`: the job workers that claim and
//! fly the Monte Carlo batches under their leases ([`worker`]), woken across processes on
//! PostgreSQL ([`wake`]), the duty pass that does what a
//! request leaves for later ([`duties`]: fits finished surfaces, submits confirming runs, solves
//! goals), the nightly re-optimisation on its clock ([`nightly`]), and the retention pass that drops
//! the impacts nobody uses ([`retention`]). Each is a tokio loop over the
//! [`Planner`](crate::planning::Planner); the planner itself is request in, answer out.

pub mod duties;
pub mod nightly;
pub mod retention;
pub mod wake;
pub mod worker;
