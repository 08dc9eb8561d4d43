//! The accept loop of `serve` (in place of `axum::serve`, which has neither timeouts nor a
//! connection limit): every connection is served by hyper's HTTP/1.1 server with a header-read
//! timeout, at most `max_connections` are open at once, accept errors are retried, and shutdown
//! drains the open connections for a bounded time.
//!
//! At the limit, a new connection is accepted and the one idle longest (waiting for a request
//! head) is closed to make room for it (`service::shedding`); only when every connection is busy
//! does the new one wait for one to end. An accept that fails for want of file descriptors closes
//! the one idle longest too.
//!
//! The header-read timeout also bounds an idle keep-alive connection: hyper 1.13 starts that timer
//! whenever it waits for a request head, the first one or the next on a kept-alive connection
//! (`tests/process/connections.rs` holds it to that). It does not run while a response streams, so an
//! event stream lives as long as its job.
//!
//! Hyper is run without closing the socket itself, so that each connection's socket comes back at
//! its end: a request hyper could not parse is then answered with a problem document in place of
//! hyper's bodiless 400 or 431 (`service::socket`).

use std::future::Future;
use std::io;
use std::net::SocketAddr;
use std::pin::pin;
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use hyper::server::conn::http1;
use hyper_util::rt::{TokioIo, TokioTimer};
use tokio::net::{TcpListener, TcpSocket, TcpStream};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};
use tokio_util::sync::CancellationToken;
use tokio_util::task::TaskTracker;

use super::shedding::{Connections, Registration, Tracked};
use super::socket::{MAX_HEAD_BYTES, Socket};

/// How long a client may take to send a request's head, and how long a kept-alive connection may
/// sit idle before the next one, s, by default. Longer than any real client needs on a slow link;
/// short enough that idle or stalled sockets give their file descriptors back within seconds.
pub const DEFAULT_HEADER_TIMEOUT_S: f64 = 20.0;
/// How long shutdown waits for open connections to finish, s, by default. Requests end within the
/// 30 s request timeout anyway, but an event stream of a running job does not end by itself; 5 s
/// leaves room, under the 10 s a container runtime gives before SIGKILL, for the workers to hand
/// their jobs back.
pub const DEFAULT_SHUTDOWN_GRACE_S: f64 = 5.0;
/// File descriptors kept out of the connection budget: 3 for stdio, 1 for the listener, about 5 for
/// the runtime (epoll, its waker, the signal pipe), 24 for SQLite (8 pooled connections, each with
/// the database, its `-wal` and its `-shm`), and the rest as headroom for what opens a file now and
/// then (a pooled connection reopened after its idle timeout, the log).
pub const FD_RESERVE: u64 = 64;
/// Largest default connection limit, whatever the file limit: a planning service has tens of users,
/// and this bounds the memory a flood of idle sockets can hold (hyper's 8 kB read buffer each, and
/// more for a client that sends large heads).
pub const DEFAULT_MAX_CONNECTIONS_CAP: usize = 8192;
/// Largest `--max-connections` accepted: Linux's default ceiling on one process's open files
/// (`fs.nr_open`, 2^20), so no larger limit could ever be reached.
pub const MAX_CONNECTIONS_CEILING: usize = 1 << 20;
/// Length of the listening socket's queue of connections not yet accepted (the kernel caps it at
/// `net.core.somaxconn`, 4096 on Linux since 5.4). Connections over the limit wait there; at the 128
/// of `TcpListener::bind` (std's and mio's) a burst overflows it, and the overflow waits on SYN-ACK
/// retransmissions (1, 2, 4 … s) instead.
pub const LISTEN_BACKLOG: u32 = 1024;
/// Pause after an accept error that is not the client's (out of file descriptors, say) before the
/// next accept: the condition lasts until a connection closes, so retrying at once would only spin.
const ACCEPT_ERROR_PAUSE: Duration = Duration::from_millis(250);
/// Longest wait, after shedding an idle connection, for its slot before shedding another: the
/// connection closes at once, unless a request reached it as it was chosen (it then finishes that
/// request first).
const SHED_WAIT: Duration = Duration::from_millis(50);

/// The limits of [`run`].
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    pub max_connections: usize,
    pub header_timeout: Duration,
    pub shutdown_grace: Duration,
}

/// A listening socket on `addr` with [`LISTEN_BACKLOG`] (and `SO_REUSEADDR` on Unix, as
/// `TcpListener::bind` sets it, so that a restart can bind at once).
pub fn bind(addr: SocketAddr) -> io::Result<TcpListener> {
    let socket = if addr.is_ipv4() { TcpSocket::new_v4()? } else { TcpSocket::new_v6()? };
    #[cfg(unix)]
    socket.set_reuseaddr(true)?;
    socket.bind(addr)?;
    socket.listen(LISTEN_BACKLOG)
}

/// The process's soft limit on open files (RLIMIT_NOFILE), none when unlimited or unknown.
pub fn open_file_limit() -> Option<u64> {
    #[cfg(unix)]
    {
        let mut limit = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
        // SAFETY: getrlimit only writes the struct it is given, which lives on this stack frame.
        let rc = unsafe { libc::getrlimit(libc::RLIMIT_NOFILE, &mut limit) };
        if rc != 0 || limit.rlim_cur == libc::RLIM_INFINITY {
            return None;
        }
        #[allow(clippy::useless_conversion)] // rlim_t is u64 on Linux, not everywhere
        Some(u64::from(limit.rlim_cur))
    }
    #[cfg(not(unix))]
    None
}

/// The connections that fit in `open_files` descriptors: [`FD_RESERVE`] stays for the rest of the
/// process, and each connection may need two, its socket and, while it streams a static file, that
/// file. At least one, at most [`DEFAULT_MAX_CONNECTIONS_CAP`]; the cap when the limit is unknown.
pub fn connections_for(open_files: Option<u64>) -> usize {
    match open_files {
        Some(n) => usize::try_from(n.saturating_sub(FD_RESERVE) / 2).unwrap_or(usize::MAX).clamp(1, DEFAULT_MAX_CONNECTIONS_CAP),
        None => DEFAULT_MAX_CONNECTIONS_CAP,
    }
}

/// The default connection limit of this process (see [`connections_for`]).
pub fn default_max_connections() -> usize {
    connections_for(open_file_limit())
}

/// True for the errors of a process out of file descriptors (EMFILE, ENFILE).
pub(crate) fn is_out_of_descriptors(e: &io::Error) -> bool {
    #[cfg(unix)]
    {
        matches!(e.raw_os_error(), Some(libc::EMFILE | libc::ENFILE))
    }
    #[cfg(not(unix))]
    {
        let _ = e;
        false
    }
}

/// An accept error that concerns only the connection being accepted (it went away first).
fn is_connection_error(e: &io::Error) -> bool {
    matches!(e.kind(), io::ErrorKind::ConnectionRefused | io::ErrorKind::ConnectionAborted | io::ErrorKind::ConnectionReset)
}

/// Serves `router` on `listener` until `shutdown` resolves; then stops accepting (the listening
/// socket is closed), lets open connections finish their request for up to `shutdown_grace`,
/// closes those still open and returns.
pub async fn run(listener: TcpListener, router: Router, limits: Limits, shutdown: impl Future<Output = ()>) {
    let mut http = http1::Builder::new();
    http.timer(TokioTimer::new()).header_read_timeout(limits.header_timeout).keep_alive(true).max_header_size(MAX_HEAD_BYTES);
    let http = Arc::new(http);
    let permits = Arc::new(Semaphore::new(limits.max_connections));
    let open = Connections::new();
    let tasks = TaskTracker::new();
    let draining = CancellationToken::new();
    let closing = CancellationToken::new();
    let mut shutdown = pin!(shutdown);
    let mut at_limit = false;
    'accepting: loop {
        let stream = tokio::select! {
            biased;
            () = &mut shutdown => break,
            accepted = listener.accept() => match accepted {
                Ok((stream, _peer)) => stream,
                Err(e) if is_connection_error(&e) => continue,
                Err(e) => {
                    let out_of_descriptors = is_out_of_descriptors(&e);
                    if out_of_descriptors {
                        tracing::error!(error = %e, "accept failed: out of file descriptors (lower --max-connections or raise the open-file limit); closing the connection idle longest and retrying");
                    } else {
                        tracing::error!(error = %e, "accept failed; retrying");
                    }
                    let pause = if out_of_descriptors && open.shed_oldest_idle() { SHED_WAIT } else { ACCEPT_ERROR_PAUSE };
                    tokio::select! {
                        biased;
                        () = &mut shutdown => break,
                        () = tokio::time::sleep(pause) => continue,
                    }
                }
            },
        };
        // At the limit, the connection idle longest makes room; when none is idle, the new one
        // waits for a connection to end or to become idle.
        let permit = loop {
            if let Ok(p) = permits.clone().try_acquire_owned() {
                break p;
            }
            if !at_limit {
                tracing::warn!(
                    max_connections = limits.max_connections,
                    "connection limit reached; closing the connections idle longest to make room"
                );
                at_limit = true;
            }
            let shed = open.shed_oldest_idle();
            tokio::select! {
                biased;
                () = &mut shutdown => break 'accepting,
                p = permits.clone().acquire_owned() => break p.expect("the semaphore is never closed"),
                () = tokio::time::sleep(SHED_WAIT), if shed => {}
                () = open.became_idle(), if !shed => {}
            }
        };
        if at_limit && permits.available_permits() > limits.max_connections / 2 {
            at_limit = false;
        }
        // Registered here, not in its task: a connection accepted is one the next accept may shed,
        // even before its task first runs (registered there, a burst of new connections left none
        // to shed, and the loop waited for the header timeout).
        let registration = open.register();
        let shared = Shared { http: http.clone(), router: router.clone(), draining: draining.clone(), closing: closing.clone() };
        tasks.spawn(shared.serve(stream, permit, registration));
    }
    drop(listener);
    draining.cancel();
    tasks.close();
    if tokio::time::timeout(limits.shutdown_grace, tasks.wait()).await.is_err() {
        tracing::warn!(
            open = tasks.len(),
            grace_s = limits.shutdown_grace.as_secs_f64(),
            "closing connections still open after the grace period"
        );
        closing.cancel();
        tasks.wait().await;
    }
}

/// What every connection of one accept loop shares.
struct Shared {
    http: Arc<http1::Builder>,
    router: Router,
    /// Finish the request in progress and close (an idle connection closes at once).
    draining: CancellationToken,
    /// Close now.
    closing: CancellationToken,
}

impl Shared {
    /// Serves one connection to its end, to `closing`, or until it is shed while idle; then gives
    /// back its place and its `permit`.
    async fn serve(self, stream: TcpStream, permit: OwnedSemaphorePermit, registration: Registration) {
        let activity = registration.activity.clone();
        let socket = TokioIo::new(Socket::new(stream, activity.clone()));
        let mut conn = self.http.serve_connection(socket, Tracked::new(self.router, activity.clone()));
        let mut graceful = false;
        let ended = loop {
            tokio::select! {
                biased;
                ended = std::future::poll_fn(|cx| conn.poll_without_shutdown(cx)) => break Some(ended),
                () = self.closing.cancelled() => break None,
                () = self.draining.cancelled(), if !graceful => {
                    std::pin::Pin::new(&mut conn).graceful_shutdown();
                    graceful = true;
                }
                () = activity.shed() => {
                    if activity.is_shed() {
                        break None;
                    }
                    // A request came in as the connection was chosen: it is served, then the
                    // connection closes.
                    std::pin::Pin::new(&mut conn).graceful_shutdown();
                    graceful = true;
                }
            }
        };
        if let Some(ended) = ended {
            if let Err(e) = &ended {
                // Header timeouts, clients that hang up mid-request, malformed requests.
                tracing::debug!(error = %e, "connection ended with an error");
            }
            let socket = conn.into_parts().io.into_inner();
            tokio::select! {
                () = socket.finish(&ended) => {}
                () = self.closing.cancelled() => {}
                () = activity.shed() => {}
            }
        }
        drop(registration);
        drop(permit);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_keeps_the_reserve_and_two_descriptors_a_connection() {
        assert_eq!(connections_for(Some(256)), 96);
        assert_eq!(connections_for(Some(1024)), 480);
        assert_eq!(connections_for(Some(64)), 1);
        assert_eq!(connections_for(Some(0)), 1);
        assert_eq!(connections_for(Some(1 << 20)), DEFAULT_MAX_CONNECTIONS_CAP);
        assert_eq!(connections_for(None), DEFAULT_MAX_CONNECTIONS_CAP);
    }

    #[test]
    fn descriptor_exhaustion_is_recognised() {
        #[cfg(unix)]
        {
            assert!(is_out_of_descriptors(&io::Error::from_raw_os_error(libc::EMFILE)));
            assert!(is_out_of_descriptors(&io::Error::from_raw_os_error(libc::ENFILE)));
        }
        assert!(!is_out_of_descriptors(&io::Error::from(io::ErrorKind::NotFound)));
    }
}
