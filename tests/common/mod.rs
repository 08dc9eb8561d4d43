//! What the tests that run the service in their own process share: a fresh database file, a
//! loopback configuration, and a started server.

#![allow(dead_code)] // each test binary uses its own part

use std::path::PathBuf;

use tolplan::service::{ServeConfig, serve};

/// A database path in a fresh directory, unique to this test binary's process and `name`.
pub fn temp_db(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tolplan-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir.join("test.db")
}

/// Port 0 on loopback, one worker, a fresh database, the repository's `static/`.
pub fn config(suite: &str, name: &str, token: Option<&str>) -> ServeConfig {
    ServeConfig {
        bind: "127.0.0.1:0".parse().unwrap(),
        db: temp_db(suite, name),
        workers: 1,
        token: token.map(str::to_string),
        cors_origins: vec![],
        static_dir: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("static"),
        max_queue: 100,
        lease_s: 30.0,
        nightly_at: None,
        max_connections: None,
        header_timeout_s: tolplan::service::listener::DEFAULT_HEADER_TIMEOUT_S,
        shutdown_grace_s: tolplan::service::listener::DEFAULT_SHUTDOWN_GRACE_S,
    }
}

/// Starts a server in this process; returns its base URL.
pub async fn start(config: ServeConfig) -> String {
    // The server's log (an internal error's detail, say) is shown with a failing test's output.
    let _ = tracing_subscriber::fmt().with_test_writer().try_init();
    let (tx, rx) = tokio::sync::oneshot::channel();
    tokio::spawn(async move {
        serve(config, move |addr| {
            let _ = tx.send(addr);
        })
        .await
        .unwrap();
    });
    format!("http://{}", rx.await.unwrap())
}
