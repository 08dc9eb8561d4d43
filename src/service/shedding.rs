//! Which open connections are idle, so that the accept loop can make room at its limit.
//!
//! A connection is idle while it waits for a request head: its first one, or the next on a
//! kept-alive connection, a half-sent head included. It is busy from the moment hyper hands a
//! request to the router until the response has gone out: while the handler runs, while it reads
//! the request's body, while the response streams (an event stream, a large answer to a slow
//! reader). When every connection is taken and another arrives, the accept loop closes the
//! connection idle longest ([`Connections::shed_oldest_idle`]); a busy one is never cut. So one
//! client holding idle sockets, or re-opening every socket the server closes, costs others at
//! most the time to accept past its sockets, not the header timeout per generation of them
//! (before: health timed out at 10 s behind 300 idle sockets at a 256-descriptor limit).
//!
//! Why not a limit per peer address: behind a reverse proxy every client is the proxy's address,
//! and on one machine every client is 127.0.0.1, so such a limit would refuse the health probe
//! together with the flood. Shedding the idle whatever their address keeps health answering.
//!
//! What a connection does is told by the router's side ([`Tracked`]: a request handed over makes
//! it busy, its response body dropped by hyper marks the answer written) and by its socket (the
//! flush after that answer makes it idle again; see `service::socket`): hyper drops the body when
//! the last frame is in its write buffer, and flushes that buffer before it reads the next head.

use std::collections::HashMap;
use std::convert::Infallible;
use std::future::Future;
use std::pin::Pin;
use std::sync::atomic::{AtomicU8, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll};
use std::time::Instant;

use axum::Router;
use axum::body::{Body, Bytes};
use hyper::body::{Frame, Incoming, SizeHint};
use hyper_util::service::TowerToHyperService;
use tokio::sync::Notify;

/// Waiting for a request head.
const IDLE: u8 = 0;
/// A request handed to the router and not yet answered.
const BUSY: u8 = 1;
/// The response's last frame taken by hyper, not yet flushed to the socket.
const ANSWERED: u8 = 2;
/// Chosen by the accept loop to be closed while idle.
const SHED: u8 = 3;

/// What one connection is doing.
#[derive(Debug)]
pub struct Activity {
    state: AtomicU8,
    /// When it last became idle, µs since its registry's epoch.
    idle_since_us: AtomicU64,
    /// Wakes the connection's task when it is shed.
    shed: Notify,
    connections: Arc<Connections>,
}

impl Activity {
    /// A request was handed to the router.
    fn request(&self) {
        self.state.store(BUSY, Ordering::Release);
    }

    /// Hyper took the response's last frame (it drops the body then, or at once for an empty one).
    fn answered(&self) {
        let _ = self.state.compare_exchange(BUSY, ANSWERED, Ordering::AcqRel, Ordering::Acquire);
    }

    /// The socket was flushed: after an answer, the connection waits for its next request head.
    pub fn flushed(&self) {
        if self.state.load(Ordering::Acquire) == ANSWERED {
            self.idle_since_us.store(self.connections.now_us(), Ordering::Release);
            if self.state.compare_exchange(ANSWERED, IDLE, Ordering::AcqRel, Ordering::Acquire).is_ok() {
                self.connections.became_idle.notify_one();
            }
        }
    }

    /// Whether the accept loop chose to close it (while it was idle).
    pub fn is_shed(&self) -> bool {
        self.state.load(Ordering::Acquire) == SHED
    }

    /// Resolves when the accept loop sheds this connection. A request may have arrived between the
    /// choice and the wake-up: [`Self::is_shed`] then says false, and the connection should close
    /// after that request instead.
    pub async fn shed(&self) {
        self.shed.notified().await;
    }
}

/// The open connections of one accept loop.
#[derive(Debug)]
pub struct Connections {
    epoch: Instant,
    open: Mutex<HashMap<u64, Arc<Activity>>>,
    next_key: AtomicU64,
    became_idle: Notify,
}

impl Connections {
    pub fn new() -> Arc<Self> {
        Arc::new(Connections { epoch: Instant::now(), open: Mutex::default(), next_key: AtomicU64::new(0), became_idle: Notify::new() })
    }

    fn now_us(&self) -> u64 {
        u64::try_from(self.epoch.elapsed().as_micros()).unwrap_or(u64::MAX)
    }

    /// A new connection, idle until its first request; it leaves the registry when the returned
    /// guard is dropped.
    pub fn register(self: &Arc<Self>) -> Registration {
        let key = self.next_key.fetch_add(1, Ordering::Relaxed);
        let activity = Arc::new(Activity {
            state: AtomicU8::new(IDLE),
            idle_since_us: AtomicU64::new(self.now_us()),
            shed: Notify::new(),
            connections: self.clone(),
        });
        if let Ok(mut open) = self.open.lock() {
            open.insert(key, activity.clone());
        }
        Registration { key, activity }
    }

    /// Marks the connection idle longest to be closed and wakes it; false when none is idle.
    pub fn shed_oldest_idle(&self) -> bool {
        let Ok(open) = self.open.lock() else { return false };
        let oldest =
            open.values().filter(|a| a.state.load(Ordering::Acquire) == IDLE).min_by_key(|a| a.idle_since_us.load(Ordering::Acquire));
        match oldest {
            Some(a) if a.state.compare_exchange(IDLE, SHED, Ordering::AcqRel, Ordering::Acquire).is_ok() => {
                a.shed.notify_one();
                true
            }
            _ => false,
        }
    }

    /// Resolves when a connection has become idle since the last call (at once if one did).
    pub async fn became_idle(&self) {
        self.became_idle.notified().await;
    }
}

/// A connection's place in [`Connections`], given up when dropped.
#[derive(Debug)]
pub struct Registration {
    key: u64,
    pub activity: Arc<Activity>,
}

impl Drop for Registration {
    fn drop(&mut self) {
        if let Ok(mut open) = self.activity.connections.open.lock() {
            open.remove(&self.key);
        }
    }
}

/// The router as hyper calls it on one connection, telling the connection's [`Activity`] when a
/// request comes in and when its response has been taken.
#[derive(Clone)]
pub struct Tracked {
    router: TowerToHyperService<Router>,
    activity: Arc<Activity>,
}

impl Tracked {
    pub fn new(router: Router, activity: Arc<Activity>) -> Self {
        Tracked { router: TowerToHyperService::new(router), activity }
    }
}

impl hyper::service::Service<hyper::Request<Incoming>> for Tracked {
    type Response = hyper::Response<TrackedBody>;
    type Error = Infallible;
    /// Boxed, so that the connection can be polled without being pinned and its socket taken back
    /// at its end (`poll_without_shutdown` and `into_parts` need an `Unpin` future).
    type Future = Pin<Box<dyn Future<Output = Result<Self::Response, Infallible>> + Send>>;

    fn call(&self, request: hyper::Request<Incoming>) -> Self::Future {
        self.activity.request();
        let answer = hyper::service::Service::call(&self.router, request);
        let activity = self.activity.clone();
        Box::pin(async move {
            let response = answer.await?;
            Ok(response.map(|inner| TrackedBody { inner, activity }))
        })
    }
}

/// A response body that marks its connection's answer taken when hyper drops it.
pub struct TrackedBody {
    inner: Body,
    activity: Arc<Activity>,
}

impl Drop for TrackedBody {
    fn drop(&mut self) {
        self.activity.answered();
    }
}

impl hyper::body::Body for TrackedBody {
    type Data = Bytes;
    type Error = axum::Error;

    fn poll_frame(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Option<Result<Frame<Bytes>, axum::Error>>> {
        Pin::new(&mut self.inner).poll_frame(cx)
    }

    fn is_end_stream(&self) -> bool {
        self.inner.is_end_stream()
    }

    fn size_hint(&self) -> SizeHint {
        self.inner.size_hint()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_connection_idle_longest_is_shed_and_never_a_busy_one() {
        let connections = Connections::new();
        let (a, b, c) = (connections.register(), connections.register(), connections.register());
        // a is busy, b went idle after c.
        a.activity.request();
        b.activity.request();
        b.activity.answered();
        std::thread::sleep(std::time::Duration::from_millis(2));
        b.activity.flushed();
        assert!(connections.shed_oldest_idle());
        assert!(c.activity.is_shed() && !b.activity.is_shed() && !a.activity.is_shed());
        assert!(connections.shed_oldest_idle());
        assert!(b.activity.is_shed());
        // Only the busy one is left: nothing to shed, and a flush before the answer changes nothing.
        a.activity.flushed();
        assert!(!connections.shed_oldest_idle());
        // A dropped registration leaves the registry.
        drop(a);
        assert_eq!(connections.open.lock().unwrap().len(), 2);
    }

    #[test]
    fn a_request_arriving_as_the_connection_is_shed_wins() {
        let connections = Connections::new();
        let a = connections.register();
        assert!(connections.shed_oldest_idle());
        a.activity.request();
        assert!(!a.activity.is_shed(), "the connection serves the request, then closes");
    }
}
