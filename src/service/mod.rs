//! The planning service: the axum router under `/api`, the static page at `/`, and the server's
//! life cycle (its job workers, duty pass and nightly pass). The handlers parse, call the
//! [`Planner`](crate::planning::Planner) and render; the flights run in the workers.

pub mod answer_cache;
pub mod api;
mod auth;
mod coding;
mod conditional;
pub mod config;
pub mod error;
mod handlers;
mod json;
pub mod listener;
mod pages;
mod problems;
mod shedding;
mod socket;
mod static_files;

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::extract::Request;
use axum::http::{HeaderValue, Method, StatusCode, header};
use axum::middleware;
use axum::routing::{get, post};
use tokio_util::sync::CancellationToken;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::services::ServeDir;
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::TraceLayer;

use crate::error::ValidationError;
use crate::planning::Planner;
use crate::runtime::{duties, nightly, retention, worker};
use answer_cache::AnswerCache;
pub use handlers::health::OPENAPI_YAML;
use handlers::{calibrations, cost_tables, evaluations, health, imports, jobs, measurement_sets, optimisations, rockets, surfaces};

/// Largest request body, bytes
/// (JSON bodies; other bodies may be four times this, tower-http's backstop.)
pub const BODY_LIMIT_BYTES: usize = 1 << 20;
/// Longest a request may take, s (the flights run in the workers, not in requests).
pub const REQUEST_TIMEOUT_S: u64 = 30;

/// What the handlers share.
#[derive(Clone)]
pub struct AppState {
    pub planner: Planner,
    pub answers: Arc<AnswerCache>,
    pub token: Option<Arc<String>>,
}

/// The application: `/api` (every route but health, the spec and its page behind the token, when one
/// is set) and the static page. `cors_origins` empty means no CORS headers.
pub fn app(state: AppState, static_dir: Option<PathBuf>, cors_origins: &[String]) -> Router {
    let protected = Router::new()
        .route("/rockets", get(rockets::list_rockets).post(rockets::create_rocket))
        .route("/rockets/reference", get(rockets::reference_rocket))
        .route("/rockets/preview", post(rockets::preview_rocket))
        .route("/rockets/{id}", get(rockets::get_rocket))
        .route("/rockets/{id}/calibrations", post(calibrations::create_calibration))
        .route("/cost-tables", get(cost_tables::list_cost_tables).post(cost_tables::create_cost_table))
        .route("/cost-tables/{id}", get(cost_tables::get_cost_table).put(cost_tables::update_cost_table))
        .route("/cost-tables/{id}/versions", get(cost_tables::cost_table_versions))
        .route("/cost-tables/{id}/tradeoff", get(cost_tables::cost_table_tradeoff))
        .route("/measurement-sets", get(measurement_sets::list_measurement_sets).post(measurement_sets::create_measurement_set))
        .route("/measurement-sets/{id}", get(measurement_sets::get_measurement_set).put(measurement_sets::update_measurement_set))
        .route("/measurement-sets/{id}/versions", get(measurement_sets::measurement_set_versions))
        .route("/evaluations", get(evaluations::list_evaluations).post(evaluations::create_evaluation))
        .route("/evaluations/{id}", get(evaluations::get_evaluation))
        .route("/surfaces", get(surfaces::list_surfaces).post(surfaces::create_surface))
        .route("/surfaces/{id}", get(surfaces::get_surface))
        .route("/surfaces/{id}/contributions", post(surfaces::contributions))
        .route("/optimisations", get(optimisations::list_goals).post(optimisations::create_goal))
        .route("/optimisations/{id}", get(optimisations::get_goal))
        .route("/optimisations/{id}/history", get(optimisations::goal_history))
        .route("/jobs", get(jobs::list_jobs))
        .route("/jobs/{id}", get(jobs::get_job))
        .route("/jobs/{id}/cancel", post(jobs::cancel_job))
        .route("/jobs/{id}/events", get(jobs::job_events))
        .route("/imports/thrust-curve", post(imports::import_thrust_curve))
        .route("/imports/rocketpy", post(imports::import_rocketpy))
        .route_layer(middleware::from_fn_with_state(state.clone(), auth::require_token));
    let files = static_dir.map_or(static_files::Files::Embedded, |dir| static_files::Files::Directory(ServeDir::new(dir)));
    let api = Router::new()
        .route("/health", get(health::health))
        .route("/openapi.yaml", get(health::openapi))
        .route("/schemas/design.json", get(health::design_schema))
        .route("/docs", get(health::docs).layer(axum::Extension(files.clone())))
        .merge(protected)
        .fallback(handlers::not_found);
    let mut router = Router::new()
        .nest("/api", api)
        .fallback(move |req: Request| static_files::serve(files.clone(), req))
        // JSON bodies over the limit get the API's error shape from the extractor (axum's limit);
        // tower-http's layer is the backstop for everything else.
        .layer(axum::extract::DefaultBodyLimit::max(BODY_LIMIT_BYTES))
        .layer(RequestBodyLimitLayer::new(4 * BODY_LIMIT_BYTES))
        .layer(TimeoutLayer::with_status_code(StatusCode::REQUEST_TIMEOUT, Duration::from_secs(REQUEST_TIMEOUT_S)))
        .layer(middleware::from_fn(problems::as_problem))
        .layer(tower_http::compression::CompressionLayer::new())
        // Outside compression: a gzip answer gets its own strong ETag ("abc-gzip").
        .layer(middleware::from_fn(conditional::tag_per_coding))
        .layer(TraceLayer::new_for_http())
        .with_state(state);
    if !cors_origins.is_empty() {
        let origins: Vec<HeaderValue> = cors_origins.iter().filter_map(|o| o.parse().ok()).collect();
        router = router.layer(
            CorsLayer::new()
                .allow_origin(AllowOrigin::list(origins))
                .allow_methods([Method::GET, Method::POST, Method::PUT])
                .allow_headers([header::CONTENT_TYPE, header::AUTHORIZATION]),
        );
    }
    router
}

/// How to run the service.
#[derive(Debug, Clone)]
pub struct ServeConfig {
    pub bind: SocketAddr,
    pub db: PathBuf,
    pub workers: usize,
    pub token: Option<String>,
    pub cors_origins: Vec<String>,
    /// The page's directory, read at each request (for page development); none for the page
    /// built into the binary.
    pub static_dir: Option<PathBuf>,
    pub max_queue: usize,
    /// Job lease, s (see [`worker::DEFAULT_LEASE_S`]).
    pub lease_s: f64,
    /// Samples per batch of the jobs this server submits, claimed and committed as one
    /// ([`crate::store::batches::DEFAULT_BATCH_SAMPLES`] by default).
    pub batch_samples: u64,
    /// When to re-solve changed goals every day (UTC); none for no nightly run.
    pub nightly_at: Option<nightly::DayTime>,
    /// Most connections open at once; none for [`listener::default_max_connections`], derived from
    /// the open-file limit.
    pub max_connections: Option<usize>,
    /// Longest wait for a request's head, and longest idle time of a kept-alive connection, s
    /// ([`listener::DEFAULT_HEADER_TIMEOUT_S`]).
    pub header_timeout_s: f64,
    /// Longest wait for open connections at shutdown, s ([`listener::DEFAULT_SHUTDOWN_GRACE_S`]).
    pub shutdown_grace_s: f64,
    /// Longest wait for a database connection, s: past it a request answers 503 with
    /// `Retry-After` ([`crate::store::DEFAULT_DB_TIMEOUT`]).
    pub db_timeout_s: f64,
    /// Most database connections of the process; none for [`config::serve_db_pool_default`].
    pub db_pool: Option<usize>,
    /// The database password, from `--db-password-file` (PostgreSQL).
    pub db_password: Option<crate::planning::Password>,
    /// Days the impacts of an evaluation no goal refers to are kept after its last use
    /// ([`crate::runtime::retention`]); the server's retention pass drops older ones.
    pub keep_days: u32,
    /// A test hook, 1 in service: every surface's variances are multiplied by it
    /// ([`Planner::with_surface_scale`]).
    pub surface_scale: f64,
}

/// Why the service would not start.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error("{0}")]
    Invalid(#[from] ValidationError),
    #[error(
        "refusing to bind {0} without an API token: anyone on the network could use the service; set --api-token (or TOLPLAN_API_TOKEN), or bind to 127.0.0.1"
    )]
    OpenBind(SocketAddr),
    /// `db` as [`Planner::describe_db`] shows it (a PostgreSQL URL without its password).
    #[error("cannot open the database {db}: {source}")]
    Database { db: String, source: sqlx::Error },
    #[error("cannot listen on {addr}: {source}")]
    Listen { addr: SocketAddr, source: std::io::Error },
    #[error("server error: {0}")]
    Server(std::io::Error),
}

/// Runs the service until SIGTERM or Ctrl-C: then it stops accepting, lets open connections finish
/// for up to the shutdown grace, lets the running batches commit or releases their jobs, and
/// returns. `on_listening` gets the bound address (port 0 picks one).
pub async fn serve(config: ServeConfig, on_listening: impl FnOnce(SocketAddr)) -> Result<(), ServeError> {
    config.validate()?;
    if !config.bind.ip().is_loopback() && config.token.is_none() {
        return Err(ServeError::OpenBind(config.bind));
    }
    // The database and the address first: a start that fails prints its one error line and nothing
    // before it.
    let options = crate::planning::DbOptions {
        timeout: Duration::from_secs_f64(config.db_timeout_s),
        pool: Some(config.db_pool.unwrap_or_else(|| config::serve_db_pool_default(config.workers)) as u32),
        password: config.db_password.clone(),
        application_name: None,
    }
    .named("serve");
    let planner = Planner::open_with(&config.db, config.max_queue, &options)
        .await
        .map_err(|source| ServeError::Database { db: Planner::describe_db(&config.db), source })?
        .with_surface_scale(config.surface_scale)
        .with_batch_samples(config.batch_samples);
    let listener = listener::bind(config.bind).map_err(|source| ServeError::Listen { addr: config.bind, source })?;
    if let Some(dir) = config.static_dir.as_ref().filter(|d| !d.is_dir()) {
        tracing::warn!(static_dir = %dir.display(), "the static directory is missing: / will answer 404");
    }
    let limits = listener::Limits {
        max_connections: config.max_connections.unwrap_or_else(listener::default_max_connections),
        header_timeout: Duration::from_secs_f64(config.header_timeout_s),
        shutdown_grace: Duration::from_secs_f64(config.shutdown_grace_s),
    };
    let budget = listener::default_max_connections();
    if limits.max_connections > budget {
        tracing::warn!(
            max_connections = limits.max_connections,
            budget,
            open_file_limit = listener::open_file_limit(),
            "more connections allowed than file descriptors for them: expect accept errors (retried) under load"
        );
    }
    tracing::info!(
        max_connections = limits.max_connections,
        open_file_limit = listener::open_file_limit(),
        header_timeout_s = config.header_timeout_s,
        "connection limits"
    );
    let shutdown = CancellationToken::new();
    let workers: Vec<_> = (0..config.workers)
        .map(|k| tokio::spawn(worker::worker(planner.clone(), worker::worker_name(k), config.lease_s, shutdown.clone())))
        .collect();
    // Whatever a crash left undone is carried out first, then every duty as it comes.
    let duty_pass = tokio::spawn(duties::run(planner.clone(), shutdown.clone()));
    let nightly =
        config.nightly_at.map(|at| tokio::spawn(nightly::run(planner.clone(), at, Arc::new(nightly::SystemClock), shutdown.clone())));
    let answers: Arc<AnswerCache> = Arc::default();
    let cache = answers.clone();
    let retention = tokio::spawn(retention::run(planner.clone(), config.keep_days, move |id| cache.remove(id), shutdown.clone()));
    let state = AppState { planner, answers, token: config.token.map(Arc::new) };
    let router = app(state, config.static_dir.clone(), &config.cors_origins);
    let addr = listener.local_addr().map_err(ServeError::Server)?;
    on_listening(addr);
    let stop = shutdown.clone();
    listener::run(listener, router, limits, async move {
        shutdown_signal().await;
        // The workers stop at their next batch while the connections drain.
        stop.cancel();
    })
    .await;
    for w in workers.into_iter().chain([duty_pass, retention]).chain(nightly) {
        let _ = w.await;
    }
    Ok(())
}

/// Resolves at Ctrl-C or SIGTERM: how `serve` and `worker` know to stop.
pub async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        if let Ok(mut s) = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            s.recv().await;
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {}
        _ = term => {}
    }
}
